// AddressSanitizer's defaults for the program in sanitized builds (the sanitize and debug
// presets; ASAN_OPTIONS still overrides them). The physics plug-in carries copies of the layers
// the program also has, and binds to the program's own (apps/CMakeLists.txt): the ODR check's
// default level reports every such global as defined twice when the plug-in is loaded. Level 1
// still reports two definitions of different sizes, which would be a real violation.
extern "C" const char* __asan_default_options() { return "detect_odr_violation=1"; }
