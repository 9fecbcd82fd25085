/*
 * Binary processor: the pointwise sweep that the logic PEs share (no neighbourhood: the beats of A
 * and B stream through the PE four rows at a time).
 */
#ifndef FOVEACL_BINARY_POINTWISE_H
#define FOVEACL_BINARY_POINTWISE_H

#include "common/foveacl.h"

/*
 * Applies EXPR, an expression of x = A[i] and y = B[i], to the 32 beats of one fovea (global or
 * local memory; lane FCL_LANE() takes every FCL_LANES-th beat), accumulating the output's status
 * into *STATUS when WITH_STATUS.  A statement.
 */
#define BIN_POINTWISE_SWEEP(A, B, DST, EXPR, WITH_STATUS, STATUS)                                   \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = FCL_LANE(); fcl_i < BIN_BEATS_PER_FOVEA; fcl_i += FCL_LANES) {             \
            const bin_beat_t x = (A)[fcl_i], y = (B)[fcl_i];                                        \
            const bin_beat_t fcl_out = (EXPR);                                                      \
            if (WITH_STATUS) fcl_status_beat((STATUS), fcl_out, (DST)[fcl_i]);                      \
            (DST)[fcl_i] = fcl_out;                                                                 \
        }                                                                                           \
    }

#endif /* FOVEACL_BINARY_POINTWISE_H */
