// Placeholder module: replaced by the discrete-elastic-rod binding.
#include <nanobind/nanobind.h>
NB_MODULE(_rodcore, m) { m.def("abi_version", []() { return 1; }); }
