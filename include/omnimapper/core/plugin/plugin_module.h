// Plugin modules: plugins in a shared library loaded at run time (dlopen),
// the stock heavy ones (PCL, OpenCV, Open3D) and a user's own.
//
// A module is a shared library (CMake `add_library(x MODULE ...)`) that
// exports exactly two C entry points, both written by one macro:
//
//   #include "omnimapper/core/plugin/plugin_module.h"
//   core::Status registerMyPlugins(core::PluginRegistry& registry);  // as for static linking
//   OMNIMAPPER_PLUGIN_MODULE(registerMyPlugins)
//
//   omnimapper_plugin_abi()        -> const PluginModuleAbi*: what the module was built with
//   omnimapper_register_plugins()  -> calls the register function on the host's registry
//
// The loader (loadPluginModule) reads the ABI record first and calls the
// register function only when the module matches this program exactly: the
// same OmniMapper version and plugin ABI number, the same compiler family and
// C++ standard library (with the same std::string ABI), and the same sizes of
// the types that cross the boundary. A module links its own (static) copy of
// the OmniMapper libraries it uses, with their symbols kept local
// (-Wl,--exclude-libs,ALL), so objects made in the module (plugins, factors,
// readers) are used by the host through their virtual functions and the types
// declared in core; matching versions is what makes that safe.
//
// Ownership and lifetime: a loaded module stays loaded until the process
// exits (the registry's factories and every plugin object's code live in
// it), so there is no unload. Loading is not thread-safe: load at start-up,
// from one thread, like registering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/plugin/plugin_registry.h"

/// The OmniMapper release these headers belong to (a test checks it equals the
/// project version in CMakeLists.txt).
#define OMNIMAPPER_RELEASE_VERSION "0.1.0"

namespace omnimapper::core {

/// Bumped whenever a type that crosses the module boundary changes layout or
/// meaning without the release version changing (development builds).
inline constexpr std::uint32_t kPluginAbiVersion = 1;

/// What a module (or the host) was built with. A plain C layout, so a module
/// from any OmniMapper version can be read far enough to say why it does not
/// fit: `struct_size` and `abi_version` come first and never move.
struct PluginModuleAbi {
  std::uint32_t struct_size;       ///< sizeof(PluginModuleAbi) of the module's build
  std::uint32_t abi_version;       ///< kPluginAbiVersion
  const char* omnimapper_version;  ///< OMNIMAPPER_RELEASE_VERSION, e.g. "0.1.0"
  const char* compiler;            ///< e.g. "GCC 12.2", "Clang 14.0" (major.minor)
  const char* stdlib;              ///< e.g. "libstdc++ 20230528 cxx11-abi"
  std::uint32_t sizeof_registry;   ///< sizeof(PluginRegistry)
  std::uint32_t sizeof_params;     ///< sizeof(ParameterMap)
  std::uint32_t sizeof_status;     ///< sizeof(Status)
  std::uint32_t sizeof_string;     ///< sizeof(std::string)
  std::uint32_t sizeof_function;   ///< sizeof(PluginFactory<MeasurementPlugin>)
  std::uint32_t sizeof_element;    ///< sizeof(Element)
};

namespace detail {
#define OMNIMAPPER_PLUGIN_STR2(x) #x
#define OMNIMAPPER_PLUGIN_STR(x) OMNIMAPPER_PLUGIN_STR2(x)
#if defined(__clang__)
#define OMNIMAPPER_PLUGIN_COMPILER \
  "Clang " OMNIMAPPER_PLUGIN_STR(__clang_major__) "." OMNIMAPPER_PLUGIN_STR(__clang_minor__)
#elif defined(__GNUC__)
#define OMNIMAPPER_PLUGIN_COMPILER \
  "GCC " OMNIMAPPER_PLUGIN_STR(__GNUC__) "." OMNIMAPPER_PLUGIN_STR(__GNUC_MINOR__)
#else
#define OMNIMAPPER_PLUGIN_COMPILER "unknown compiler"
#endif
#if defined(__GLIBCXX__)
#if _GLIBCXX_USE_CXX11_ABI
#define OMNIMAPPER_PLUGIN_STDLIB "libstdc++ " OMNIMAPPER_PLUGIN_STR(__GLIBCXX__) " cxx11-abi"
#else
#define OMNIMAPPER_PLUGIN_STDLIB "libstdc++ " OMNIMAPPER_PLUGIN_STR(__GLIBCXX__) " old-abi"
#endif
#elif defined(_LIBCPP_VERSION)
#define OMNIMAPPER_PLUGIN_STDLIB "libc++ " OMNIMAPPER_PLUGIN_STR(_LIBCPP_VERSION)
#else
#define OMNIMAPPER_PLUGIN_STDLIB "unknown C++ library"
#endif
}  // namespace detail

/// The ABI record of the code that includes this header, as compiled there:
/// the host calls it for its own, OMNIMAPPER_PLUGIN_MODULE exports the module's.
inline const PluginModuleAbi& thisBuildPluginAbi() {
  static const PluginModuleAbi abi{
      static_cast<std::uint32_t>(sizeof(PluginModuleAbi)),
      kPluginAbiVersion,
      OMNIMAPPER_RELEASE_VERSION,
      OMNIMAPPER_PLUGIN_COMPILER,
      OMNIMAPPER_PLUGIN_STDLIB,
      static_cast<std::uint32_t>(sizeof(PluginRegistry)),
      static_cast<std::uint32_t>(sizeof(ParameterMap)),
      static_cast<std::uint32_t>(sizeof(Status)),
      static_cast<std::uint32_t>(sizeof(std::string)),
      static_cast<std::uint32_t>(sizeof(PluginFactory<MeasurementPlugin>)),
      static_cast<std::uint32_t>(sizeof(Element)),
  };
  return abi;
}

/// Why `module` cannot be used by a host built as `host`; empty when it can.
/// Names both sides, e.g. "built for OmniMapper 0.2.0 (plugin ABI 3, GCC 13.1,
/// ...), this program is OmniMapper 0.1.0 (plugin ABI 1, GCC 12.2, ...)".
std::string pluginAbiMismatch(const PluginModuleAbi& module, const PluginModuleAbi& host);

/// The two exported symbol names.
inline constexpr char kPluginAbiSymbol[] = "omnimapper_plugin_abi";
inline constexpr char kPluginRegisterSymbol[] = "omnimapper_register_plugins";

/// The entry points' C types.
using PluginAbiFunction = const PluginModuleAbi* (*)();
using PluginRegisterFunction = void (*)(PluginRegistry* registry, Status* status);

/// A module that was loaded and registered its types.
struct LoadedPluginModule {
  std::filesystem::path path;  ///< as given to loadPluginModule
  /// The (kind, type) pairs it registered, sorted, found by comparing the
  /// registry before and after.
  std::vector<std::pair<PluginKind, std::string>> types;
};

/// Loads the module at `path` and lets it register its types in `registry`.
/// Errors (each naming the file): no such file; the dynamic loader's message
/// (not a shared library, a missing dependency); "not an OmniMapper plugin
/// module" when omnimapper_plugin_abi or omnimapper_register_plugins is
/// missing; an ABI mismatch naming both builds (pluginAbiMismatch); the
/// register function's own error (e.g. a type name already registered).
/// A module that fails a check is unloaded again; one that registered is kept
/// loaded until exit (see the file comment).
Result<LoadedPluginModule> loadPluginModule(const std::filesystem::path& path,
                                            PluginRegistry& registry);

}  // namespace omnimapper::core

/// Defines a module's two entry points around `register_function`, a
/// `core::Status (core::PluginRegistry&)` function. Use once per module, at
/// global scope. Exceptions thrown by the function become its error status.
#define OMNIMAPPER_PLUGIN_MODULE(register_function)                                               \
  extern "C" __attribute__((visibility("default"))) const ::omnimapper::core::PluginModuleAbi*    \
  omnimapper_plugin_abi() {                                                                       \
    return &::omnimapper::core::thisBuildPluginAbi();                                             \
  }                                                                                               \
  extern "C" __attribute__((visibility("default"))) void omnimapper_register_plugins(             \
      ::omnimapper::core::PluginRegistry* registry, ::omnimapper::core::Status* status) {         \
    try {                                                                                         \
      *status = register_function(*registry);                                                     \
    } catch (const std::exception& e) {                                                           \
      *status = ::omnimapper::core::Status::Error(std::string("registering threw: ") + e.what()); \
    }                                                                                             \
  }
