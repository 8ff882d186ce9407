// The form-factor oracle of Hanrahan, Salzman and Aupperle 1991 (section 4.1): refine while
// the larger of the two estimated factors exceeds eps. The visible fraction scales it, so a
// pair that the rays found fully hidden is never refined.
#include <algorithm>

#include "hierarchy/oracle.h"

namespace hrad {

namespace {
class FOracle final : public Oracle {
 public:
  std::string name() const override { return "f"; }
  double default_eps() const override { return 0.015; }
  bool uses_radiosity() const override { return false; }
  double measure(const LinkEstimate& l) const override {
    return std::max(l.rs.F, l.sr.F) * l.V;
  }
};
}  // namespace

std::unique_ptr<Oracle> make_oracle_f() { return std::make_unique<FOracle>(); }

}  // namespace hrad
