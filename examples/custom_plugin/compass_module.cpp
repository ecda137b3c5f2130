// The compass as a plugin module: the same registration function as the
// statically linked program (main.cpp), behind the two entry points of
// core/plugin/plugin_module.h, so the stock `omnimapper` program can load it
// from a config's `plugin_modules:` list (compass_2d_module.yaml, written by
// CMakeLists.txt) -- no program of your own needed.
#include "compass_plugin.h"
#include "omnimapper/core/plugin/plugin_module.h"

OMNIMAPPER_PLUGIN_MODULE(compass_example::registerCompassPlugin)
