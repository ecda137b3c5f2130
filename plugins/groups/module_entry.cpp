// The entry points of one stock plugin module (plugin_module.h): the build
// compiles this file once per module with OMNIMAPPER_MODULE_REGISTER naming
// its group's register function (plugin_groups.h).
#include "omnimapper/core/plugin/plugin_module.h"
#include "omnimapper/plugins/plugin_groups.h"

#ifndef OMNIMAPPER_MODULE_REGISTER
#error "OMNIMAPPER_MODULE_REGISTER must name the module's register function"
#endif

OMNIMAPPER_PLUGIN_MODULE(omnimapper::plugins::OMNIMAPPER_MODULE_REGISTER)
