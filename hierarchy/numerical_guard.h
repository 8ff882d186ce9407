// Numerical guards: a NaN or an infinity in a link's form factor or an element's radiosity is
// caught where it arises and reported with the element (patch, level, quadtree path) and the
// link (receiver and source) that produced it.
//
// NumericalError is not an input error: hrad reports it as a failure ("hrad: failed: ...")
// and exits with status 1, writing no output.
#pragma once

#include <stdexcept>
#include <string>

#include "hierarchy/element.h"

namespace hrad {

struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "element 12 (patch 3, level 2, path 1.3)": the path lists the child index at each level.
std::string describe_element(const Elements& elements, uint32_t e);

// Throws NumericalError unless F is finite and not negative.
void check_link_factor(const Elements& elements, uint32_t receiver, uint32_t source, double F);

// Throws NumericalError unless every channel of B is finite; `where` says what computed it.
void check_radiosity(const Elements& elements, uint32_t e, const RGB& B, const char* where);

}  // namespace hrad
