#include "omnimapper/io/order_policy.h"

#include "omnimapper/core/base/enum_names.h"

namespace omnimapper::io {

namespace {
constexpr core::EnumName<OrderPolicy> kOrderPolicyNames[] = {
    {OrderPolicy::kFail, "fail"}, {OrderPolicy::kSkip, "skip"}, {OrderPolicy::kReorder, "reorder"}};
}  // namespace

const char* orderPolicyName(OrderPolicy policy) {
  return core::enumName(kOrderPolicyNames, policy);
}

core::Result<OrderPolicy> parseOrderPolicy(const std::string& name) {
  return core::parseEnum(kOrderPolicyNames, name, "order policy");
}

std::string unsortedStampError(const std::string& where, const std::string& stamp, bool duplicate,
                               const std::string& previous, const std::string& previous_stamp) {
  return where + "timestamp " + stamp + " s " + (duplicate ? "repeats" : "is before") +
         " the one " + previous + " (" + previous_stamp +
         " s); stamps must increase (error_policy: skip or reorder)";
}

}  // namespace omnimapper::io
