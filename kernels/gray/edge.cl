/*
 * Grayscale processor PE "orientation-selective edge": a 3x3 Sobel compass mask, correlated with the
 * window (the same arithmetic as cv2.filter2D, which correlates).  The immediate selects the
 * orientation theta of the intensity gradient that gives a positive response, in degrees, measured
 * counter-clockwise from the +x axis with y pointing up in the picture (row 0 is the top row).  The
 * masks are EDGE_MASKS of foveacl/machine/dimensions.py, compiled in as FCL_EDGE_MASKS:
 *
 *   imm 0 deg        45 deg             90 deg             135 deg
 *   -1  0  1         0  1  2            1  2  1            2  1  0
 *   -2  0  2        -1  0  1            0  0  0            1  0 -1
 *   -1  0  1        -2 -1  0           -1 -2 -1            0 -1 -2
 *
 * Reference: cv2.filter2D(x, -1, EDGE_MASKS[theta], borderType=cv2.BORDER_REPLICATE).
 * Border: replicate.  Work-group: (1, 1, 1), one fovea.  Immediate: the orientation in degrees
 * (0, 45, 90 or 135; the host rejects any other value before a launch).
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "gray/window3x3.h"

/* the masks of orientations 0, FCL_EDGE_STEP_DEGREES, 2 * FCL_EDGE_STEP_DEGREES, ..., row-major */
__constant float EDGE_MASKS[FCL_EDGE_ORIENTATIONS * 9] = {FCL_EDGE_MASKS};

inline gray_vec_t pe_edge(const gray_window_t w, const float degrees) {
    /* clamped only to keep the index in bounds: the host has checked the immediate */
    const int index =
        FCL_CLAMP((int)(degrees / FCL_EDGE_STEP_DEGREES), 0, FCL_EDGE_ORIENTATIONS - 1);
    __constant const float *k = EDGE_MASKS + 9 * index;
    return k[0] * w.nw + k[1] * w.n + k[2] * w.ne + k[3] * w.w + k[4] * w.c + k[5] * w.e +
           k[6] * w.sw + k[7] * w.s + k[8] * w.se;
}

#define PE_gray_edge(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                   \
    GRAY_WINDOW_SWEEP(TAPS, A, DST, pe_edge, IMM)
FCL_PE_KERNEL(gray_edge, G, G, G)
