// CGAL is built without thread support (CGAL_HAS_NO_THREADS, CMakeLists.txt): its lazy exact
// numbers then share plain reference counts and statics. Every entry into the two CGAL
// translation units (intersections_cgal.cpp, cutting_cgal.cpp) holds this lock, so that two
// scenes loaded at once (the Python module releases the GIL) never meet inside CGAL.
#pragma once

#include <mutex>

namespace hrad {

std::mutex& cgal_mutex();  // defined in intersections_cgal.cpp

}  // namespace hrad
