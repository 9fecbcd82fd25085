/*
 * Full-frame preprocessor PE "contrast enhancement": a 7 x 7 zero-sum integer convolution of the
 * uint8 frame (correlation, as cv2.filter2D), into an int16 contrast plane.
 * Reference: cv2.filter2D(frame, cv2.CV_16S, K, borderType=cv2.BORDER_REPLICATE).
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 *
 * The coefficients K (row-major, 49 int16) come from the host, which checks that they sum to zero
 * and that the positive and the negative ones each sum to at most 128, so no partial sum leaves
 * the int16 range.  They are compiled in (-DFCL_CONTRAST_K=k0,k1,...,k48), as an FPGA bitstream has
 * its mask in the logic: zero taps cost nothing and the multiplications fold into shifts.  The
 * default (CENTRE_SURROUND of foveacl/machine/dimensions.py) is a centre-surround mask that answers
 * small dark objects on a brighter surround with a positive response.
 */
#include "preproc/frame.h"

#ifndef FCL_CONTRAST_K
#error "FCL_CONTRAST_K is not defined: the host compiles the mask in (foveacl.machine.dimensions.contrast_define)"
#endif
__constant short k[49] = {FCL_CONTRAST_K};

/* acc += row KROW of the kernel applied to the seven taps */
#define CONTRAST_ACCUMULATE(ACC, KROW)                                                              \
    FCL_UNROLL                                                                                      \
    for (int fcl_dx = 0; fcl_dx < 2 * RADIUS + 1; ++fcl_dx)                                         \
        ACC += (short16)(k[(KROW) * 7 + fcl_dx]) * taps.d[fcl_dx];

FCL_FOVEA_KERNEL void preproc_contrast(__global const uchar *restrict frame,
                                       __global short *restrict contrast, const int width,
                                       const int height, const int pitch) {
    const int y0 = (int)get_group_id(0) * BAND_ROWS;
    FCL_PIPELINE
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {
        short16 a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0, a6 = 0; /* rows r-3 .. r+3 */
        FCL_PIPELINE
        for (int r = y0 - RADIUS; r < y0 + BAND_ROWS + RADIUS; ++r) {
            strip_taps_t taps;
            row_taps_u8(frame + FCL_CLAMP(r, 0, height - 1) * pitch, x0, width, &taps);
            CONTRAST_ACCUMULATE(a0, 6)
            CONTRAST_ACCUMULATE(a1, 5)
            CONTRAST_ACCUMULATE(a2, 4)
            CONTRAST_ACCUMULATE(a3, 3)
            CONTRAST_ACCUMULATE(a4, 2)
            CONTRAST_ACCUMULATE(a5, 1)
            CONTRAST_ACCUMULATE(a6, 0)
            const int y = r - RADIUS; /* a0 is complete */
            if (y >= y0) *(__global short16 *)(contrast + y * pitch + x0) = a0;
            WINDOW7_PUSH(a0, a1, a2, a3, a4, a5, a6, 0)
        }
    }
}
