/*
 * Binary processor PEs "AND", "OR", "XOR" (two inputs, one output) and "NOT".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 * Reference: NumPy's &, |, ^, ~ on bool arrays (cv2.bitwise_*).
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "binary/pointwise.h"

#define PE_binary_and(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                    \
    BIN_POINTWISE_SWEEP(A, B, DST, x & y, WITH_STATUS, STATUS)
#define PE_binary_or(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                    \
    BIN_POINTWISE_SWEEP(A, B, DST, x | y, WITH_STATUS, STATUS)
#define PE_binary_xor(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                    \
    BIN_POINTWISE_SWEEP(A, B, DST, x ^ y, WITH_STATUS, STATUS)
#define PE_binary_not(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                    \
    BIN_POINTWISE_SWEEP(A, B, DST, ~x, WITH_STATUS, STATUS)

FCL_PE_KERNEL(binary_and, B, B, B)
FCL_PE_KERNEL(binary_or, B, B, B)
FCL_PE_KERNEL(binary_xor, B, B, B)
FCL_PE_KERNEL(binary_not, B, B, B)
