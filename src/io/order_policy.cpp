#include "omnimapper/io/order_policy.h"

namespace omnimapper::io {

const char* orderPolicyName(OrderPolicy policy) {
  switch (policy) {
    case OrderPolicy::kFail:
      return "fail";
    case OrderPolicy::kSkip:
      return "skip";
    case OrderPolicy::kReorder:
      return "reorder";
  }
  return "?";
}

core::Result<OrderPolicy> parseOrderPolicy(const std::string& name) {
  for (OrderPolicy p : {OrderPolicy::kFail, OrderPolicy::kSkip, OrderPolicy::kReorder}) {
    if (name == orderPolicyName(p)) return p;
  }
  return core::Status::Error("unknown order policy '" + name + "'; known: fail, skip, reorder");
}

std::string unsortedStampError(const std::string& where, const std::string& stamp, bool duplicate,
                               const std::string& previous, const std::string& previous_stamp) {
  return where + "timestamp " + stamp + " s " + (duplicate ? "repeats" : "is before") +
         " the one " + previous + " (" + previous_stamp +
         " s); stamps must increase (error_policy: skip or reorder)";
}

}  // namespace omnimapper::io
