// snn_geometry.vh: the block geometry of the banked layer-1 and depth memories (docs/rtl.md),
// derived from the generated snn_config.vh (include that first). Hand-written on purpose: it holds
// no parameter value, only the rule that turns WIDTH, HEIGHT and SPAN into the memory layout, so
// that the Python mirror (verif/common/geometry.py) and the RTL agree and a test checks it.
//
// The frame is cut into blocks of BR rows x BC columns. 1V bank i holds image rows r with
// r mod BR == i (one word = the BC counters of one block row), 1H bank j holds columns with
// c mod BC == j (one word = the BR counters of one block column). Because BR, BC >= SPAN the SPAN
// updates of one event land in SPAN different banks, one read-modify-write each per clock; and one
// word address (block index) reads a whole BR x BC block from all banks for the epoch-end scan.
// BR is the smallest divisor of HEIGHT in [SPAN, 2 SPAN) whose quotient is a power of two (480 -> 15
// rows, 640 -> 20 columns: 32 x 32 = 1024 block words, a perfect fit for 1K-deep block RAM); if there
// is none, BR = SPAN and the last block row is padded. The bound keeps the block small: its rows and
// columns are banks and its pixels the scan's per-clock adders, so a large divisor (346 = 2 x 173)
// would cost far more logic than the padded words (docs/rtl.md).

function automatic integer snn_pick_block(input integer n, input integer span);
    integer d, q;
    begin
        snn_pick_block = span;
        for (d = 2 * span - 1; d >= span; d = d - 1) begin
            q = n / d;
            if ((n % d == 0) && ((q & (q - 1)) == 0)) snn_pick_block = d;
        end
    end
endfunction

// Waived (UNUSEDPARAM): every module that includes this file uses only some of the geometry.
/* verilator lint_off UNUSEDPARAM */
localparam integer BR = snn_pick_block(HEIGHT, SPAN);           // rows per block = 1V banks
localparam integer BC = snn_pick_block(WIDTH, SPAN);            // columns per block = 1H banks
localparam integer NRB = (HEIGHT + BR - 1) / BR;                // block rows
localparam integer NCB = (WIDTH + BC - 1) / BC;                 // block columns
localparam integer NWORDS = NRB * NCB;                          // words per bank
localparam integer WA_BITS = (NWORDS > 1) ? $clog2(NWORDS) : 1;   // word address
localparam integer LI_BITS = $clog2(((BR > BC) ? BR : BC) + 1) + 1;      // index inside a block
/* verilator lint_on UNUSEDPARAM */
