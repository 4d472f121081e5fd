#pragma once
// SUNDIALS' serial vector operations compiled with this project's flags, installed into a serial
// N_Vector's operation table. Clones copy the table, so every vector CVODES makes from the
// installed one (history arrays, sensitivities, the linear solver's work vectors) uses them.
//
// Why: Debian's SUNDIALS 6.4.1 libraries are built without optimization (every routine keeps its
// variables on the stack), and on the seed arm CVODES spends a quarter of a sensitivity run in
// these loops over a few dozen entries. The definitions are NVECTOR_SERIAL's (SUNDIALS'
// documentation), evaluated entry by entry, so an output may be the same vector as an input.
// Norms and dot products sum in another order than the library's: they agree to round-off.
#include <sundials/sundials_nvector.h>

namespace flexplan {

/// Installs the elementwise operations (linear sum, constant, product, quotient, scale, absolute
/// value, inverse, added constant, compare, inverse test), the reductions (dot product, max norm,
/// weighted RMS norm, minimum) and the fused and vector-array operations CVODES calls (linear
/// combination, scale-add-multi, their array forms, array linear sum, scale, constant and weighted
/// RMS norms) into v's table; the others stay the library's. Throws std::invalid_argument unless
/// v is a serial vector (N_VNew_Serial or a clone of one).
void installSerialVectorOps(N_Vector v);

}  // namespace flexplan
