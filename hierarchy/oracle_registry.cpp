// The oracles known by name. To add one: a file hierarchy/oracle_NAME.cpp defining
// make_oracle_NAME(), and NAME in the list below.
#include <algorithm>

#include "hierarchy/oracle.h"
#include "util/check.h"

#define HRAD_ORACLES(X) \
  X(f)                  \
  X(bf)                 \
  X(error)              \
  X(power)

namespace hrad {

#define HRAD_DECLARE_ORACLE(NAME) std::unique_ptr<Oracle> make_oracle_##NAME();
HRAD_ORACLES(HRAD_DECLARE_ORACLE)
#undef HRAD_DECLARE_ORACLE

namespace {
struct OracleEntry {
  const char* name;
  std::unique_ptr<Oracle> (*make)();
};
#define HRAD_ORACLE_ENTRY(NAME) {#NAME, &make_oracle_##NAME},
const OracleEntry kOracles[] = {HRAD_ORACLES(HRAD_ORACLE_ENTRY)};
#undef HRAD_ORACLE_ENTRY
}  // namespace

std::vector<std::string> oracle_names() {
  std::vector<std::string> names;
  for (const auto& o : kOracles) names.push_back(o.name);
  return names;
}

std::unique_ptr<Oracle> make_oracle(const std::string& name) {
  for (const auto& o : kOracles) {
    if (name == o.name) return o.make();
  }
  std::string known;
  for (const auto& o : kOracles) known += std::string(known.empty() ? "" : ", ") + o.name;
  throw input_error("--oracle", 0, "unknown oracle '" + name + "'; use one of: " + known);
}

OracleAnswer ask_oracle(const Oracle& oracle, const LinkEstimate& link, double eps) {
  OracleAnswer a;
  a.measure = oracle.measure(link);
  if (!(a.measure > eps)) return a;
  // F_rs > F_sr: s subtends the larger solid angle seen from r, so s is the one to split.
  const bool prefer_source = link.rs.F >= link.sr.F;
  if (prefer_source ? link.source_splittable : link.receiver_splittable) {
    a.action = prefer_source ? Refinement::split_source : Refinement::split_receiver;
  } else if (prefer_source ? link.receiver_splittable : link.source_splittable) {
    a.action = prefer_source ? Refinement::split_receiver : Refinement::split_source;
  }
  return a;
}

}  // namespace hrad
