// Compiled-here kernels for SUNDIALS' serial N_Vector.
//
// Debian 12's libsundials (6.4.1) is built without optimisation: its serial vector kernels run
// at about 23 instructions per element (callgrind on this project: N_VLinearSum on 13 entries
// costs about 320 instructions), and for the 13- to 37-entry states here those kernels are most
// of CVODE's time per step. SUNDIALS lets a program supply its own vector operations (the ops
// table of a generic N_Vector is public, and N_VClone copies it), so installFastSerialOps()
// replaces the standard, fused and vector-array kernels of a serial vector by loops compiled
// with this project's flags. The data layout (NV_CONTENT_S) and every semantic stay those of
// the serial vector: tests/test_nvector_ops.cpp checks each kernel against Debian's original on
// the same inputs, aliased outputs included.
//
// Call it on the template vector before any solver clones it (CVodeInit, ERKStepCreate, the
// nonlinear and linear solvers). Operations not listed in the .cpp keep Debian's kernels.
#pragma once

#include <sundials/sundials_nvector.h>

namespace morpheus {

void installFastSerialOps(N_Vector v);

}  // namespace morpheus
