#include "hierarchy/numerical_guard.h"

#include <cmath>
#include <sstream>

namespace hrad {

std::string describe_element(const Elements& elements, uint32_t e) {
  std::ostringstream s;
  s << "element " << e;
  if (e >= elements.size()) return s.str() + " (not in the hierarchy)";
  if (elements.is_cluster(e)) {
    const ClusterNode& c = elements.cluster[e];
    s << " (cluster of " << (c.end - c.first) << " patches)";
    return s.str();
  }
  const int level = elements.level[e];
  s << " (patch " << elements.patch[e] << ", level " << level << ", path ";
  if (level == 0) s << "root";
  for (int l = 1; l <= level; ++l) {
    s << (l > 1 ? "." : "") << ((elements.path[e] >> (2 * (l - 1))) & 3u);
  }
  s << ")";
  return s.str();
}

void check_link_factor(const Elements& elements, uint32_t receiver, uint32_t source, double F) {
  if (std::isfinite(F) && F >= 0) return;
  std::ostringstream s;
  s << "form factor " << F << " on the link from receiver " << describe_element(elements, receiver)
    << " to source " << describe_element(elements, source);
  throw NumericalError(s.str());
}

void check_radiosity(const Elements& elements, uint32_t e, const RGB& B, const char* where) {
  if (B.allFinite()) return;
  std::ostringstream s;
  s << "radiosity (" << B[0] << ", " << B[1] << ", " << B[2] << ") at "
    << describe_element(elements, e) << " from " << where;
  throw NumericalError(s.str());
}

}  // namespace hrad
