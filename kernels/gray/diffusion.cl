/*
 * Grayscale processor PE "diffusion": one explicit step of the heat equation,
 *     out = x + rate * L(x),   L = [[0, 1, 0], [1, -4, 1], [0, 1, 0]].
 * Reference: x + rate * cv2.filter2D(x, -1, L, borderType=cv2.BORDER_REPLICATE).
 * Border: replicate.  Work-group: (1, 1, 1), one fovea.  Immediate: rate.
 * A k-step diffusion is k launches (k instructions on the FPGA), ping-ponging two slots.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "gray/window3x3.h"

inline gray_vec_t pe_diffusion(const gray_window_t w, const float rate) {
    const gray_vec_t laplacian = w.n + w.w - 4.0f * w.c + w.e + w.s;
    return w.c + rate * laplacian;
}

#define PE_gray_diffusion(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                   \
    GRAY_WINDOW_SWEEP(TAPS, A, DST, pe_diffusion, IMM)
FCL_PE_KERNEL(gray_diffusion, G, G, G)
