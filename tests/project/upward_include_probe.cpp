// Built only by the ctests architecture.upward_include_*: a source of a layer below planning/io
// that includes an io header. With FLEXPLAN_PROBE_ALLOWED it links the io layer and compiles; without,
// it links only the kinds layer and must fail to find the header.
#include "planning/io/problem_file.hpp"

int flexplanUpwardIncludeProbe() { return 0; }
