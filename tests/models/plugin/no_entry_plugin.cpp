// A loadable library without the plug-in's entry point (src/gg/models/model_plugin.h): the loader
// must refuse it by name (tests/models/test_plugin_cli.cpp).
extern "C" __attribute__((visibility("default"))) int gg_test_not_a_plugin() { return 1; }
