/*
 * foveacl.h - the one header shared by every foveacl kernel.
 *
 * Hardware mapping (Zarandy et al., "On-board see-and-avoid system", sections 5.3-5.4):
 *   - a fovea is a 128x128 window, held by the FPGA in one block-RAM slot;
 *   - the grayscale processor streams a fovea row by row through a three-line input buffer that
 *     presents a 3x3 neighbourhood to the selected processing element (PE), one pixel per clock;
 *   - the binary processor does the same with 128-bit rows: a linear array of 128 one-bit PEs
 *     computes a whole row per clock.
 *
 * Every kernel in this suite is therefore, by default, a *single work-item kernel*: one work-group of
 * exactly one work-item processes one fovea, sweeping its rows in a loop with fixed bounds.  That is
 * the style that FPGA OpenCL compilers (AMD Vitis, Intel FPGA SDK) pipeline best, and on a CPU
 * device (PoCL) it lets the compiler keep the line buffer in vector registers and L1.  The launch
 * is global = (N), local = (1): work-group g is fovea g (for the full-frame preprocessor, band g of
 * 32 rows; see preproc/frame.h).
 *
 * Work-item shape of the PE kernels.  Built with -DFOVEACL_WORK_ITEMS=W (W a power of two up to
 * 128; the host passes 128 on GPUs), a processing-element kernel is an NDRange kernel instead:
 * work-group g of W work-items ("lanes") is still fovea g, launched as global = (N * W),
 * local = (W).  Every sweep hands lane FCL_LANE() its share of the fovea with fixed bounds (gray:
 * strips x bands of rows, one row of 16 pixels per lane at W = 128; binary: beats of four rows),
 * the lanes' status words are reduced in local memory, and a PE that needs the whole fovea at
 * once (reconstruction) meets at FCL_LANE_BARRIER().  Each output pixel is computed by the same
 * arithmetic in either shape, so the bits are the same (validation/test_work_items.py).  The fused
 * interpreter and the other kernels are single work-item kernels always.
 *
 * Portability profiles.  The pragmas an HLS compiler needs are macros that expand to nothing on
 * ordinary OpenCL devices (PoCL, GPUs):
 *   default            - nothing (PoCL, NVIDIA, any OpenCL 1.2 device)
 *   AMD Vitis          - defined(__xilinx__) or -DFOVEACL_PROFILE_VITIS
 *   Intel FPGA (opt.)  - -DFOVEACL_PROFILE_INTEL (the Intel FPGA SDK for OpenCL is deprecated)
 *
 * Data layout.
 *   gray fovea   : 128 rows x 128 float32, row-major; a row is 8 x float16 ("gray vectors").
 *   binary fovea : 128 rows x 128 bits; a row is 4 little-endian uint32 words, word k bit b is column
 *                  32k+b.  Kernels read a row as one ulong2 (.x = columns 0..63, .y = 64..127; the
 *                  host checks that the device is little-endian) and four rows as one 512-bit beat
 *                  (ulong8), the width of one AXI burst beat on the FPGA's memory interface.
 */
#ifndef FOVEACL_H
#define FOVEACL_H

/* ---- HLS portability macros ------------------------------------------------------------------ */
#if defined(__xilinx__) || defined(FOVEACL_PROFILE_VITIS)
#define FOVEACL_PROFILE_NAME "vitis"
/* pipeline the following loop with initiation interval 1 */
#define FCL_PIPELINE __attribute__((xcl_pipeline_loop(1)))
/* fully unroll the following fixed-bound loop */
#define FCL_UNROLL __attribute__((opencl_unroll_hint))
/* split an on-chip array into registers along dimension DIM (line buffers) */
#define FCL_PARTITION(DIM) __attribute__((xcl_array_partition(complete, DIM)))
/* let the tool overlap the load / compute / store stages of a kernel */
#define FCL_DATAFLOW __attribute__((xcl_dataflow))
#elif defined(FOVEACL_PROFILE_INTEL)
#define FOVEACL_PROFILE_NAME "intel"
#define FCL_PIPELINE _Pragma("ii 1")
#define FCL_UNROLL _Pragma("unroll")
#define FCL_PARTITION(DIM) __attribute__((register))
#define FCL_DATAFLOW
#else
#define FOVEACL_PROFILE_NAME "default"
#define FCL_PIPELINE
#define FCL_UNROLL
#define FCL_PARTITION(DIM)
#define FCL_DATAFLOW
#endif

/* Results must not depend on whether a device fuses a*b+c: the references (OpenCV, NumPy) round
 * the product and the sum separately. */
#pragma OPENCL FP_CONTRACT OFF

/* one work-group = one work-item = one fovea (see the header comment) */
#define FCL_FOVEA_KERNEL __kernel __attribute__((reqd_work_group_size(1, 1, 1)))

/* the PE kernels' shape: FOVEACL_WORK_ITEMS lanes per fovea (see the header comment) */
#ifndef FOVEACL_WORK_ITEMS
#define FOVEACL_WORK_ITEMS 1
#endif
#if FOVEACL_WORK_ITEMS < 1 || FOVEACL_WORK_ITEMS > 128 || (FOVEACL_WORK_ITEMS & (FOVEACL_WORK_ITEMS - 1))
#error "FOVEACL_WORK_ITEMS: 1, or a power of two up to 128"
#endif
#define FCL_LANES FOVEACL_WORK_ITEMS
#define FCL_PE_WORK_GROUP __kernel __attribute__((reqd_work_group_size(FCL_LANES, 1, 1)))
#if FCL_LANES > 1
#define FCL_LANE() ((int)get_local_id(0))
#define FCL_LANE_BARRIER() barrier(CLK_LOCAL_MEM_FENCE)
#else
#define FCL_LANE() 0
#define FCL_LANE_BARRIER()
#endif
/* the lanes that share COUNT items, each taking COUNT / that many (COUNT a power of two) */
#define FCL_SHARING_LANES(COUNT) (FCL_LANES < (COUNT) ? FCL_LANES : (COUNT))

/*
 * Active foveas.  Built with -DFOVEACL_FOVEA_LIST=1, a processor kernel takes one more argument, the
 * list of foveas to process, and work-group g works on fovea fcl_fovea_list[g]; the other foveas of
 * the batch are left as they are.  That is how the soft core skips foveas that are done (a loop
 * whose change flag cleared, a candidate mask that is black).  Without it, work-group g is fovea g.
 */
#ifndef FOVEACL_FOVEA_LIST
#define FOVEACL_FOVEA_LIST 0
#endif
#if FOVEACL_FOVEA_LIST
#define FCL_FOVEA_LIST_ARG , __global const uint *restrict fcl_fovea_list
#define FCL_FOVEA() ((size_t)fcl_fovea_list[get_group_id(0)])
#else
#define FCL_FOVEA_LIST_ARG
#define FCL_FOVEA() ((size_t)get_group_id(0))
#endif

/*
 * Lane moves.  FCL_SHUFFLE2(MASK_TYPE, a, b, i0, i1, ...) picks lanes of the concatenation a:b, like
 * OpenCL's shuffle2(a, b, (MASK_TYPE)(i0, i1, ...)).  Under clang-based compilers (PoCL, Vitis,
 * Intel FPGA SDK) it is __builtin_shufflevector, one IR instruction, because PoCL 3 calls its
 * shuffle2() out of line.  Vector literals assembled from pieces are avoided on the hot paths too:
 * Oclgrind 21.10's uninitialised-value checker crashes on them, and on some same-vector
 * shufflevectors, so the host builds for Oclgrind with -DFOVEACL_LIBRARY_SHUFFLE (shuffle2()).
 */
#if defined(__clang__) && !defined(FOVEACL_LIBRARY_SHUFFLE)
#define FCL_SHUFFLE2(MASK_TYPE, a, b, ...) __builtin_shufflevector((a), (b), __VA_ARGS__)
#else
#define FCL_SHUFFLE2(MASK_TYPE, a, b, ...) shuffle2((a), (b), (MASK_TYPE)(__VA_ARGS__))
#endif

/* Vector conversion (non-saturating, as convert_T) and population count as compiler builtins: PoCL 3
 * calls convert_T() and popcount() out of line. */
#if defined(__clang__) && !defined(FOVEACL_LIBRARY_SHUFFLE)
#define FCL_CONVERT(v, TYPE) __builtin_convertvector((v), TYPE)
#define FCL_POPCOUNT(x) ((uint)__builtin_popcount((uint)(x)))
#else
#define FCL_CONVERT(v, TYPE) convert_##TYPE(v)
#define FCL_POPCOUNT(x) popcount((uint)(x))
#endif

/* Min / max / clamp as plain expressions: some OpenCL CPU runtimes (PoCL 3) call their min()
 * and clamp() builtins out of line, which costs a spill of the whole window per call. */
#define FCL_MIN(a, b) ((a) < (b) ? (a) : (b))
#define FCL_MAX(a, b) ((a) > (b) ? (a) : (b))
#define FCL_CLAMP(x, lo, hi) ((x) < (lo) ? (lo) : (x) > (hi) ? (hi) : (x))

/* ---- fovea geometry ------------------------------------------------------------------------- */
/* FOVEA_SIZE and the other shared dimensions come from the host as build options (see
 * foveacl/machine/dimensions.py, the one source of them); the row types below need 128. */
#ifndef FOVEA_SIZE
#error "FOVEA_SIZE is not defined: build foveacl kernels with foveacl.machine.dimensions.kernel_defines()"
#endif
#if FOVEA_SIZE != 128
#error "binary rows are 128 bits (ulong2): FOVEA_SIZE must be 128"
#endif
#define FOVEA_PIXELS (FOVEA_SIZE * FOVEA_SIZE)

typedef float16 gray_vec_t;              /* 16 gray pixels of one row */
#define GRAY_VECS_PER_ROW 8
#define GRAY_VECS_PER_FOVEA (FOVEA_SIZE * GRAY_VECS_PER_ROW)

typedef ulong2 bin_row_t;                /* one 128-pixel binary row */
typedef ulong8 bin_beat_t;               /* four binary rows */
#define BIN_ROWS_PER_BEAT 4
#define BIN_BEATS_PER_FOVEA (FOVEA_SIZE / BIN_ROWS_PER_BEAT)

/*
 * Slot kinds.  The ISA names a fovea memory "g" (gray) or "b" (binary); a kernel argument of kind K
 * has type FCL_SLOT_TYPE_K, and one fovea spans FCL_SLOT_STRIDE_K of them.
 */
#define FCL_SLOT_TYPE_G gray_vec_t
#define FCL_SLOT_TYPE_B bin_beat_t
#define FCL_SLOT_STRIDE_G GRAY_VECS_PER_FOVEA
#define FCL_SLOT_STRIDE_B BIN_BEATS_PER_FOVEA

/* ---- global status lines, one word per fovea ---------------------------------------------- */
#define FCL_FLAG_WHITE 1u    /* every output pixel is 1 */
#define FCL_FLAG_BLACK 2u    /* every output pixel is 0 */
#define FCL_FLAG_CHANGE 4u   /* the output differs from the target slot's previous content */

/*
 * Binary kernels are built twice: with -DFOVEACL_FLAGS=1 they read the target's previous content and
 * write the status word of each fovea to flags[fovea]; without it the status logic is left out (as a
 * bitstream synthesised without status lines) and the flags argument is not touched.
 */
#ifndef FOVEACL_FLAGS
#define FOVEACL_FLAGS 0
#endif

/* a row from its two 64-bit halves (a shuffle of two broadcasts: no partially defined vector) */
inline bin_row_t fcl_row(const ulong low, const ulong high) {
    return FCL_SHUFFLE2(ulong2, (bin_row_t)(low), (bin_row_t)(high), 0, 2);
}

/* running status of one fovea's output, kept as vectors while the rows stream past and reduced to
 * one status word at the end */
typedef struct {
    bin_beat_t all_ones;    /* AND of every output beat */
    bin_beat_t any_one;     /* OR of every output beat */
    bin_beat_t any_change;  /* OR of (output XOR previous target content) */
} fcl_status_t;

/* Fields are set one by one and the struct is passed by pointer: a constant aggregate initialiser
 * becomes a copy from __constant memory, which Oclgrind 21.10's uninitialised-value checker
 * mishandles. */
inline void fcl_status_init(fcl_status_t *s) {
    s->all_ones = (bin_beat_t)(~0UL);
    s->any_one = (bin_beat_t)(0UL);
    s->any_change = (bin_beat_t)(0UL);
}

inline void fcl_status_beat(fcl_status_t *s, const bin_beat_t out, const bin_beat_t old) {
    s->all_ones &= out;
    s->any_one |= out;
    s->any_change |= out ^ old;
}

/*
 * Horizontal reductions use same-width shuffles (a butterfly) rather than .lo/.hi halving; Oclgrind
 * 21.10's uninitialised-value checker crashes on lane extracts from narrowed vectors.
 */
inline ulong fcl_and_lanes(bin_beat_t v) {
    v &= FCL_SHUFFLE2(ulong8, v, v, 4, 5, 6, 7, 0, 1, 2, 3);
    v &= FCL_SHUFFLE2(ulong8, v, v, 2, 3, 0, 1, 6, 7, 4, 5);
    v &= FCL_SHUFFLE2(ulong8, v, v, 1, 0, 3, 2, 5, 4, 7, 6);
    return v.s0;
}

inline ulong fcl_or_lanes(bin_beat_t v) {
    v |= FCL_SHUFFLE2(ulong8, v, v, 4, 5, 6, 7, 0, 1, 2, 3);
    v |= FCL_SHUFFLE2(ulong8, v, v, 2, 3, 0, 1, 6, 7, 4, 5);
    v |= FCL_SHUFFLE2(ulong8, v, v, 1, 0, 3, 2, 5, 4, 7, 6);
    return v.s0;
}

/* OR of the 16 lanes of v */
inline int fcl_or_lanes16(int16 v) {
    v |= FCL_SHUFFLE2(uint16, v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7);
    v |= FCL_SHUFFLE2(uint16, v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11);
    v |= FCL_SHUFFLE2(uint16, v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
    v |= FCL_SHUFFLE2(uint16, v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
    return v.s0;
}

/* 16 comparison lanes (-1 true, 0 false) to 16 bits, lane i -> bit i */
inline uint fcl_lanes_to_bits(const int16 lanes) {
    const int16 weights = (int16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192,
                                  16384, 32768);
    return (uint)fcl_or_lanes16(lanes & weights);
}

inline uint fcl_flags_word(const ulong all_ones, const ulong any_one, const ulong any_change) {
    return (all_ones == ~0UL ? FCL_FLAG_WHITE : 0u) | (any_one == 0UL ? FCL_FLAG_BLACK : 0u) |
           (any_change != 0UL ? FCL_FLAG_CHANGE : 0u);
}

inline uint fcl_status_word(const fcl_status_t *s) {
    return fcl_flags_word(fcl_and_lanes(s->all_ones), fcl_or_lanes(s->any_one),
                          fcl_or_lanes(s->any_change));
}

/* one fovea's status word from its lanes' words: white and black where every lane's part is, a
 * change where any lane's part changed (a lane without pixels reports white and black, no change) */
inline uint fcl_reduce_status(__local const uint *words) {
    uint every = FCL_FLAG_WHITE | FCL_FLAG_BLACK, any = 0u;
    for (int k = 0; k < FCL_LANES; ++k) {
        every &= words[k];
        any |= words[k];
    }
    return every | (any & FCL_FLAG_CHANGE);
}

/* STATUS (this lane's fcl_status_t *) as the fovea's status word into *FLAG.  A statement. */
#if FCL_LANES > 1
#define FCL_LANE_STATUS_SCRATCH __local uint fcl_lane_status[FCL_LANES];
#define FCL_STORE_STATUS(FLAG, STATUS)                                                              \
    {                                                                                               \
        fcl_lane_status[FCL_LANE()] = fcl_status_word(STATUS);                                      \
        barrier(CLK_LOCAL_MEM_FENCE);                                                               \
        if (FCL_LANE() == 0) *(FLAG) = fcl_reduce_status(fcl_lane_status);                          \
    }
#else
#define FCL_LANE_STATUS_SCRATCH
#define FCL_STORE_STATUS(FLAG, STATUS) *(FLAG) = fcl_status_word(STATUS);
#endif

/*
 * Processing elements.  Every PE of the two fovea processors is launched as the FPGA's instruction
 * word describes it (paper section 5.3): two source memories a and b, a target memory dst, and an
 * immediate; binary targets also drive the status lines (flags).  A PE whose instruction has one
 * source gets it as both a and b; a PE without an immediate ignores imm.
 *
 * A PE file defines the PE's body as a statement macro named PE_<kernel name>:
 *     PE_NAME(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)
 * on one fovea (A, B, DST point at its first element, in global or local memory; TAPS is the gray
 * window's row reader for that memory, gray_taps or gray_taps_local; STATUS an fcl_status_t * that
 * the body updates when WITH_STATUS), and then FCL_PE_KERNEL(NAME, KA, KB, KT) to make the kernel,
 * KA, KB and KT the slot kinds (G or B) of a, b and dst.  The fused interpreter
 * (softcore/fused.cl) expands the same body macros on its local slots, so a PE is written once.
 */
#define FCL_PE_KERNEL(NAME, KA, KB, KT) FCL_PE_KERNEL_WITH_SCRATCH(NAME, KA, KB, KT, )

/* the same, with SCRATCH, declarations of __local memories the body uses (OpenCL allows __local
 * variables at kernel scope only); the work-group is FCL_LANES work-items (the header comment) */
#define FCL_PE_KERNEL_WITH_SCRATCH(NAME, KA, KB, KT, SCRATCH)                                       \
    FCL_PE_WORK_GROUP void NAME(__global const FCL_SLOT_TYPE_##KA *restrict a,                      \
                                __global const FCL_SLOT_TYPE_##KB *restrict b,                      \
                                __global FCL_SLOT_TYPE_##KT *restrict dst,                          \
                                __global uint *restrict flags,                                      \
                                const float imm FCL_FOVEA_LIST_ARG) {                               \
        SCRATCH                                                                                     \
        FCL_LANE_STATUS_SCRATCH                                                                     \
        const size_t fcl_fovea = FCL_FOVEA();                                                       \
        fcl_status_t fcl_status;                                                                    \
        fcl_status_init(&fcl_status);                                                               \
        PE_##NAME(gray_taps, a + fcl_fovea * FCL_SLOT_STRIDE_##KA,                                  \
                  b + fcl_fovea * FCL_SLOT_STRIDE_##KB, dst + fcl_fovea * FCL_SLOT_STRIDE_##KT,     \
                  imm, FOVEACL_FLAGS, &fcl_status);                                                 \
        if (FOVEACL_FLAGS) FCL_STORE_STATUS(flags + fcl_fovea, &fcl_status)                         \
    }

#endif /* FOVEACL_H */
