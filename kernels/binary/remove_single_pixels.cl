/*
 * Binary processor PE "single pixel removal": clears every white pixel none of whose 8 neighbours is
 * white.  Reference: x & (cv2.filter2D(x, -1, ring, borderType=BORDER_CONSTANT) > 0), ring = the 3x3
 * ones with a zero centre.
 * Border: outside pixels read as 0.  Work-group: (1, 1, 1), one fovea.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "binary/window3x3.h"

#define SINGLE_ROW_ANY(w, c, e) ((w) | (c) | (e))
#define SINGLE_OUT_HAS_NEIGHBOUR(n, h, w, c, e, s) ((c) & ((n) | (w) | (e) | (s)))

#define PE_binary_remove_single_pixels(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    BIN_WINDOW_SWEEP(A, DST, 0UL, SINGLE_ROW_ANY, SINGLE_OUT_HAS_NEIGHBOUR, WITH_STATUS, STATUS)
FCL_PE_KERNEL(binary_remove_single_pixels, B, B, B)
