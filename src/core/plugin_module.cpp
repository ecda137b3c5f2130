// Loading plugin modules (plugin_module.h). Why each check, in order:
// 1. the file exists: dlopen's own message for a missing file is a bare
//    "cannot open shared object file", which does not say which config key
//    named it, so the caller gets a plain "no such file" instead;
// 2. dlopen with RTLD_NOW, so a missing dependency (e.g. a PCL library) fails
//    here with the loader's message rather than later at a first call, and
//    RTLD_LOCAL, so the module's symbols (its own copy of the OmniMapper
//    libraries) never interpose on the host's or another module's;
// 3. the ABI record before anything else of the module runs: the register
//    function takes C++ objects of the host (PluginRegistry, std::function,
//    std::string), which are only compatible when both sides were compiled
//    from the same headers by compatible compilers.
#include "omnimapper/core/plugin/plugin_module.h"

#include <dlfcn.h>

#include <cstring>
#include <set>
#include <system_error>

namespace omnimapper::core {

namespace {

std::string describe(const PluginModuleAbi& abi) {
  return "OmniMapper " + std::string(abi.omnimapper_version) + " (plugin ABI " +
         std::to_string(abi.abi_version) + ", " + abi.compiler + ", " + abi.stdlib + ")";
}

std::set<std::pair<PluginKind, std::string>> allTypes(const PluginRegistry& registry) {
  std::set<std::pair<PluginKind, std::string>> out;
  for (PluginKind kind : kPluginKinds) {
    for (const std::string& type : registry.types(kind)) out.emplace(kind, type);
  }
  return out;
}

}  // namespace

std::string pluginAbiMismatch(const PluginModuleAbi& module, const PluginModuleAbi& host) {
  // struct_size and abi_version are read first: a record of another layout
  // cannot be trusted beyond them, so its strings are not read.
  if (module.struct_size != host.struct_size || module.abi_version != host.abi_version) {
    return "built for plugin ABI " + std::to_string(module.abi_version) + " (ABI record of " +
           std::to_string(module.struct_size) + " bytes), this program is " + describe(host) +
           " (ABI record of " + std::to_string(host.struct_size) + " bytes)";
  }
  const bool same_build = std::strcmp(module.omnimapper_version, host.omnimapper_version) == 0 &&
                          std::strcmp(module.compiler, host.compiler) == 0 &&
                          std::strcmp(module.stdlib, host.stdlib) == 0;
  if (!same_build) {
    return "built for " + describe(module) + ", this program is " + describe(host);
  }
  struct SizeCheck {
    const char* what;
    std::uint32_t module, host;
  };
  const SizeCheck sizes[] = {
      {"PluginRegistry", module.sizeof_registry, host.sizeof_registry},
      {"ParameterMap", module.sizeof_params, host.sizeof_params},
      {"Status", module.sizeof_status, host.sizeof_status},
      {"std::string", module.sizeof_string, host.sizeof_string},
      {"PluginFactory", module.sizeof_function, host.sizeof_function},
      {"Element", module.sizeof_element, host.sizeof_element},
  };
  for (const SizeCheck& s : sizes) {
    if (s.module != s.host) {
      return "built for " + describe(module) + " with sizeof(" + s.what +
             ") = " + std::to_string(s.module) + ", this program has " + std::to_string(s.host) +
             " (same version, different headers or compiler options)";
    }
  }
  return std::string();
}

Result<LoadedPluginModule> loadPluginModule(const std::filesystem::path& path,
                                            PluginRegistry& registry) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Status::Error("plugin module '" + name + "': no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    return Status::Error("plugin module '" + name + "': is a directory, expected a .so file");
  }
  // dlopen searches the library path for a name without a slash; a module is
  // always the file given, so make a bare name explicit.
  const std::string open_name = name.find('/') == std::string::npos ? "./" + name : name;
  dlerror();
  void* handle = dlopen(open_name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    return Status::Error("plugin module '" + name + "': cannot load it: " +
                         (why != nullptr ? why : "unknown dynamic loader error"));
  }
  auto abi_fn = reinterpret_cast<PluginAbiFunction>(dlsym(handle, kPluginAbiSymbol));
  auto register_fn = reinterpret_cast<PluginRegisterFunction>(dlsym(handle, kPluginRegisterSymbol));
  if (abi_fn == nullptr || register_fn == nullptr) {
    dlclose(handle);
    return Status::Error("plugin module '" + name +
                         "': not an OmniMapper plugin module (it has no " +
                         (abi_fn == nullptr ? kPluginAbiSymbol : kPluginRegisterSymbol) +
                         " entry point; define one with OMNIMAPPER_PLUGIN_MODULE, "
                         "core/plugin/plugin_module.h)");
  }
  const PluginModuleAbi* abi = abi_fn();
  if (abi == nullptr) {
    dlclose(handle);
    return Status::Error("plugin module '" + name + "': its " + kPluginAbiSymbol +
                         "() returned no ABI record");
  }
  if (const std::string why = pluginAbiMismatch(*abi, thisBuildPluginAbi()); !why.empty()) {
    dlclose(handle);
    return Status::Error("plugin module '" + name + "': ABI mismatch: it was " + why +
                         "; rebuild the module against this OmniMapper");
  }
  const auto before = allTypes(registry);
  Status status;
  register_fn(&registry, &status);
  // From here on the module stays loaded even on error: the registry may
  // already hold some of its factories.
  if (!status.ok()) {
    return Status::Error("plugin module '" + name +
                         "': registering its plugins failed: " + status.message());
  }
  LoadedPluginModule loaded;
  loaded.path = path;
  for (const auto& entry : allTypes(registry)) {
    if (before.count(entry) == 0) loaded.types.push_back(entry);
  }
  return loaded;
}

}  // namespace omnimapper::core
