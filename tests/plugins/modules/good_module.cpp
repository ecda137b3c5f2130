// A user's plugin module, as a test builds it: one measurement plugin type,
// "test_module_counter", that counts the elements it is given.
#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/plugin/plugin_module.h"

namespace {

using omnimapper::core::Element;
using omnimapper::core::MapperContext;
using omnimapper::core::MeasurementPlugin;
using omnimapper::core::ParameterMap;
using omnimapper::core::PluginRegistry;
using omnimapper::core::Result;
using omnimapper::core::Status;

class CounterPlugin : public MeasurementPlugin {
 public:
  explicit CounterPlugin(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return {"any"}; }
  Status start(MapperContext& /*context*/) override { return Status::Ok(); }
  Status process(const Element& /*element*/) override {
    ++count_;
    return Status::Ok();
  }

 private:
  std::string name_;
  int count_ = 0;
};

Status registerTestPlugins(PluginRegistry& registry) {
  return registry.registerMeasurementPlugin(
      TEST_MODULE_TYPE,
      [](const std::string& name,
         const ParameterMap& params) -> Result<std::unique_ptr<MeasurementPlugin>> {
        if (Status s = params.checkKnownKeys({"sensors"}); !s) return s;
        return std::unique_ptr<MeasurementPlugin>(std::make_unique<CounterPlugin>(name));
      });
}

}  // namespace

OMNIMAPPER_PLUGIN_MODULE(registerTestPlugins)
