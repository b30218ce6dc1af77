// Placeholder module: replaced by the compiled ODE integrators.
#include <nanobind/nanobind.h>
NB_MODULE(_odecore, m) { m.def("abi_version", []() { return 1; }); }
