/*
 * Grayscale processor: the pointwise sweep that the arithmetic PEs share (no neighbourhood, so no
 * line buffer: the pixels of A and B stream through the PE one vector of 16 at a time).
 */
#ifndef FOVEACL_GRAY_POINTWISE_H
#define FOVEACL_GRAY_POINTWISE_H

#include "common/foveacl.h"

/* Applies EXPR, an expression of x = A[i], y = B[i] and the scalar s, to one fovea (lane
 * FCL_LANE() takes every FCL_LANES-th vector).  A statement. */
#define GRAY_POINTWISE_SWEEP(A, B, S, DST, EXPR)                                                    \
    {                                                                                               \
        const float s = (S);                                                                        \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = FCL_LANE(); fcl_i < GRAY_VECS_PER_FOVEA; fcl_i += FCL_LANES) {             \
            const gray_vec_t x = (A)[fcl_i], y = (B)[fcl_i];                                        \
            (DST)[fcl_i] = (EXPR);                                                                  \
        }                                                                                           \
    }

/* |x| by clearing the sign bit: exact, and no out-of-line fabs() call on PoCL 3 */
#define GRAY_ABS(x) as_float16(as_uint16(x) & (uint16)(0x7fffffffu))

#endif /* FOVEACL_GRAY_POINTWISE_H */
