// A shared library that is not a plugin module: no OmniMapper entry points.
extern "C" __attribute__((visibility("default"))) int some_other_library_function() { return 42; }
