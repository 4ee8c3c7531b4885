// continuity: layer 4, the temporal-continuity filter of docs/fixed_point.md section 6.
//
// Once per closed epoch (start) it takes the layer-3 winner and decides whether to pass it on or to
// hold the previous output: a jump of more than sqrt(JUMP_BINS_SQ) bins from the previous output
// counts a saturating 2-bit counter up, and while that counter is below HOLD_COUNT the previous
// position is output again; a small move counts it down. An epoch without a layer-3 winner outputs
// "not valid" (position 0) and leaves the state alone. The squared bin distance comes from
// sum_sq_seq (no DSP); the state is the previous output (bins and pixels), has_prev and jump.
//
// Timing: start is sampled on edge 0; the in_* inputs must stay stable from then until done
// (epoch_tracker holds them in its input register, so no copy is kept here). done is high for the
// one cycle after edge L4_LATENCY = 2 * L4_SQ_BITS + 1 and the out_* outputs hold the result from
// then until the next done. Do not start again before done. rst (synchronous) clears the state.
// The output is the state itself: every valid output (passed or held) is also the new previous
// output, so out_x/out_y are prev_x/prev_y gated by out_valid and out_jump is the counter.
// authors_compat: the golden model's max(jump + 1, 3) is reproduced for the hold decision (a jump is
// never held) but the counter stays 2 bits wide, so the reported jump saturates at 3 where the
// Python counter keeps counting (docs/rtl_tools.md lists this difference).
`default_nettype none
module continuity (
    clk, rst, start,
    cfg_jump_bins_sq, cfg_hold_count,
    in_l3_valid, in_l3_row_bin, in_l3_col_bin, in_l3_x, in_l3_y,
    done, out_valid, out_x, out_y, out_jump
);
`include "snn_config.vh"
    localparam integer MAX_BINS = (ROW_BINS > COL_BINS) ? ROW_BINS : COL_BINS;
    localparam integer L4_SQ_BITS = (MAX_BINS <= 2) ? 1 : $clog2(MAX_BINS);
    localparam integer D2_BITS = 2 * L4_SQ_BITS + 1;

    input  wire                  clk;
    input  wire                  rst;
    input  wire                  start;
    input  wire [31:0]           cfg_jump_bins_sq;  // run-time JUMP_BINS_SQ (reset value in snn_config.vh)
    input  wire [1:0]            cfg_hold_count;    // run-time HOLD_COUNT
    input  wire                  in_l3_valid;
    input  wire [COORD_BITS-1:0] in_l3_row_bin;
    input  wire [COORD_BITS-1:0] in_l3_col_bin;
    input  wire [COORD_BITS-1:0] in_l3_x;
    input  wire [COORD_BITS-1:0] in_l3_y;
    output reg                   done;
    output reg                   out_valid;
    output wire [COORD_BITS-1:0] out_x;
    output wire [COORD_BITS-1:0] out_y;
    output wire [1:0]            out_jump;

    // previous output (the state)
    reg                  has_prev;
    reg [L4_SQ_BITS-1:0] prev_row, prev_col;
    reg [COORD_BITS-1:0] prev_x, prev_y;
    reg [1:0]            jump;

    assign out_x = out_valid ? prev_x : '0;
    assign out_y = out_valid ? prev_y : '0;
    assign out_jump = jump;

    // bins are below MAX_BINS, so their low L4_SQ_BITS bits are the whole index
    wire [L4_SQ_BITS-1:0] row_in = in_l3_row_bin[L4_SQ_BITS-1:0];
    wire [L4_SQ_BITS-1:0] col_in = in_l3_col_bin[L4_SQ_BITS-1:0];
    wire [L4_SQ_BITS-1:0] d_row = (row_in >= prev_row) ? row_in - prev_row : prev_row - row_in;
    wire [L4_SQ_BITS-1:0] d_col = (col_in >= prev_col) ? col_in - prev_col : prev_col - col_in;

    wire                 sq_busy, sq_done;
    wire [D2_BITS-1:0]   d2;
    sum_sq_seq #(.W(L4_SQ_BITS)) u_sq (
        .clk(clk), .rst(rst), .start(start), .a(d_row), .b(d_col),
        .busy(sq_busy), .done(sq_done), .sum(d2)
    );

    wire [31:0] JUMP_SQ = cfg_jump_bins_sq;
    wire [1:0]  HOLD = cfg_hold_count;
    wire [31:0] d2_32 = {{(32 - D2_BITS){1'b0}}, d2};
    wire        is_jump = d2_32 > JUMP_SQ;
    // authors_compat reproduces their max() in place of min(): the counter jumps straight to 3
    wire [1:0]  jump_up = (AUTHORS_COMPAT != 0 || jump == 2'd3) ? 2'd3 : jump + 2'd1;
    wire [1:0]  jump_dn = (jump == 2'd0) ? 2'd0 : jump - 2'd1;

    always @(posedge clk) begin
        done <= 1'b0;
        if (rst) begin
            has_prev <= 1'b0;
            prev_row <= '0;
            prev_col <= '0;
            prev_x <= '0;
            prev_y <= '0;
            jump <= 2'd0;
            out_valid <= 1'b0;
        end else if (sq_done) begin
            done <= 1'b1;
            out_valid <= in_l3_valid;
            if (in_l3_valid) begin
                if (!has_prev || !is_jump || jump_up >= HOLD) begin
                    // pass the new position on (first one, a small move, or a jump held long enough)
                    has_prev <= 1'b1;
                    prev_row <= row_in;
                    prev_col <= col_in;
                    prev_x <= in_l3_x;
                    prev_y <= in_l3_y;
                end
                // else: a jump while the counter is below HOLD_COUNT: the previous output is held
                if (has_prev) jump <= is_jump ? jump_up : jump_dn;
            end
        end
    end

    // sq_busy: layer 4 sequences on sq_done alone; bins above L4_SQ_BITS are always zero
    wire unused_ok = &{1'b0, sq_busy, in_l3_row_bin[COORD_BITS-1:L4_SQ_BITS],
                       in_l3_col_bin[COORD_BITS-1:L4_SQ_BITS]};
endmodule
`default_nettype wire
