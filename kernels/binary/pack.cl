/*
 * Binary fovea memory port: pack.  One byte per pixel (0 = black, anything else = white) in, one bit
 * per pixel out, word k bit b of a row = column 32k+b (the 128-bit row of the binary BRAM).
 * Reference: np.packbits(x, axis=-1, bitorder="little") viewed as little-endian uint32.
 * Pointwise: no border.  Work-group: (1, 1, 1), one fovea.
 */
#include "common/foveacl.h"

/* 16 bytes to 16 bits, byte i -> bit i (nonzero is white) */
inline ulong bin_bytes_to_bits(const uchar16 v) {
    return fcl_lanes_to_bits(convert_int16(v != (uchar16)(0)));
}

FCL_FOVEA_KERNEL void binary_pack(__global const uchar16 *src, __global bin_row_t *dst) {
    const size_t fovea = get_group_id(0);
    FCL_PIPELINE
    for (int y = 0; y < FOVEA_SIZE; ++y) {
        __global const uchar16 *row = src + (fovea * FOVEA_SIZE + y) * 8;
        ulong low = 0UL, high = 0UL; /* columns 0..63 and 64..127 */
        FCL_UNROLL
        for (int j = 0; j < 4; ++j) low |= bin_bytes_to_bits(row[j]) << (16 * j);
        FCL_UNROLL
        for (int j = 0; j < 4; ++j) high |= bin_bytes_to_bits(row[j + 4]) << (16 * j);
        dst[fovea * FOVEA_SIZE + y] = fcl_row(low, high);
    }
}
