/*
 * Grayscale processor PE "local average": the 3x3 mean.
 * Reference: cv2.blur(x, (3, 3), borderType=cv2.BORDER_REPLICATE).
 * Border: replicate.  Work-group: (1, 1, 1), one fovea.  Immediate: unused.
 * Rows are summed first, as OpenCV's box filter does, and the division by 9 is correctly rounded
 * (the host builds with -cl-fp32-correctly-rounded-divide-sqrt), so integer-valued inputs (uint8
 * foveas) give OpenCV's result bit for bit.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "gray/window3x3.h"

inline gray_vec_t pe_local_average(const gray_window_t w, const float imm) {
    (void)imm;
    return ((w.nw + w.n + w.ne) + (w.w + w.c + w.e) + (w.sw + w.s + w.se)) / 9.0f;
}

#define PE_gray_local_average(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                   \
    GRAY_WINDOW_SWEEP(TAPS, A, DST, pe_local_average, IMM)
FCL_PE_KERNEL(gray_local_average, G, G, G)
