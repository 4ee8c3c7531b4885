// epoch_tracker: layer 4 (temporal continuity) followed by the fusion, once per closed epoch.
//
// The epoch-end scan of snn_top hands this block one transaction per closed epoch: the epoch id,
// the layer-3 winner (valid, bin row, bin column, pixel x, pixel y) and the CNN record that is
// applied at this epoch end (the last CNN record of the epoch, if any). A fixed number of cycles
// later (TRACKER_LATENCY, below; independent of the data) the block raises out_valid for exactly one
// cycle with the layer-4 output (snn_*, jump) and the fusion output (fused_*, phase, cnn_request,
// suspect, lock) of docs/fixed_point.md sections 6 and 7. The outputs hold their value until the
// next transaction is accepted, so the result serialiser may sample them at out_valid or later.
//
// Handshake: in_valid / in_ready (ready = idle). A transaction is accepted on the rising edge where
// both are high; in_ready is low from then until out_valid (inclusive of the out_valid cycle, so a
// new transaction can be accepted on the cycle after out_valid). out_valid cannot be stalled (the
// result is registered and held). rst is synchronous, active high, and clears the layer-4 and
// fusion state (no previous position, jump 0, suspect 0, no lock, area 0, nothing fused).
//
// Latency: a transaction accepted on rising edge 0 gives out_valid high for the one cycle after
// edge TRACKER_LATENCY = 1 + L4_LATENCY + 1 + FUSION_LATENCY, where
//   L4_LATENCY     = 2 * L4_SQ_BITS + 1,  L4_SQ_BITS = max(1, $clog2(max(ROW_BINS, COL_BINS)))
//   FUSION_LATENCY = 2 * COORD_BITS + 1
// (default 640x480: 1 + 13 + 1 + 33 = 48 cycles; asserted by verif/epoch_tracker). The inputs are
// registered on the accepting edge; layer 4 starts on the next edge from that register, and the
// fusion when layer 4 is done, reading the same register and the held layer-4 outputs. Both squared
// distances (bins for layer 4, pixels for the fusion) come from sum_sq_seq, a shift-and-add unit
// that handles one multiplier bit per cycle: no DSP48 at all, a few dozen LUTs per instance, and
// the ~50 cycles are small against the epoch-end scan. Files: epoch_tracker.v, continuity.v,
// fusion.v, sum_sq_seq.v.
//
// Ports (all widths from snn_config.vh; COORD_BITS = 16):
//   clk, rst
//   cfg_*                          run-time constants of layer 4 and the fusion (docs/registers.md);
//                                  they must not change while a transaction is in flight
//   in_valid, in_ready
//   in_epoch      [31:0]           epoch id (its low bits choose the periodic CNN request)
//   in_l3_valid                    layer 3 found a winner (any layer-2 spike)
//   in_l3_row_bin [COORD_BITS-1:0] winning row bin (0..ROW_BINS-1)
//   in_l3_col_bin [COORD_BITS-1:0] winning column bin (0..COL_BINS-1)
//   in_l3_x, in_l3_y [COORD_BITS-1:0] layer-3 position in pixels (bin centre or corner)
//   in_cnn_valid                   a CNN record was applied at this epoch end
//   in_cnn_cx, in_cnn_cy [COORD_BITS-1:0], in_cnn_area [AREA_BITS-1:0], in_cnn_score [SCORE_BITS-1:0]
//                                  that record's lanes 0..3 (ignored when in_cnn_valid = 0)
//   out_valid                      one-cycle pulse: the outputs below belong to out_epoch
//   out_epoch     [31:0]           copy of in_epoch
//   out_snn_valid, out_snn_x, out_snn_y [COORD_BITS-1:0], out_jump [1:0]     layer 4
//   out_fused_valid, out_fused_x, out_fused_y [COORD_BITS-1:0], out_phase [2:0] (PHASE_*),
//   out_cnn_request, out_suspect [7:0], out_lock                            fusion
`default_nettype none
module epoch_tracker (
    clk, rst,
    cfg_jump_bins_sq, cfg_hold_count, cfg_gate_px_sq, cfg_confirm_count, cfg_cnn_score_q, cfg_near_area_px,
    cfg_cnn_period_far, cfg_cnn_period_near, cfg_fusion_hold_max,
    in_valid, in_ready, in_epoch,
    in_l3_valid, in_l3_row_bin, in_l3_col_bin, in_l3_x, in_l3_y,
    in_cnn_valid, in_cnn_cx, in_cnn_cy, in_cnn_area, in_cnn_score,
    out_valid, out_epoch,
    out_snn_valid, out_snn_x, out_snn_y, out_jump,
    out_fused_valid, out_fused_x, out_fused_y, out_phase, out_cnn_request, out_suspect, out_lock
);
`include "snn_config.vh"
    input  wire                  clk;
    input  wire                  rst;
    // run-time constants of layer 4 and the fusion (continuity.v, fusion.v), held during a close
    input  wire [31:0]           cfg_jump_bins_sq;
    input  wire [1:0]            cfg_hold_count;
    input  wire [31:0]           cfg_gate_px_sq;
    input  wire [7:0]            cfg_confirm_count;
    input  wire [SCORE_BITS:0]   cfg_cnn_score_q;
    input  wire [31:0]           cfg_near_area_px;
    input  wire [16:0]           cfg_cnn_period_far;
    input  wire [16:0]           cfg_cnn_period_near;
    input  wire [15:0]           cfg_fusion_hold_max;
    input  wire                  in_valid;
    output wire                  in_ready;
    input  wire [31:0]           in_epoch;
    input  wire                  in_l3_valid;
    input  wire [COORD_BITS-1:0] in_l3_row_bin;
    input  wire [COORD_BITS-1:0] in_l3_col_bin;
    input  wire [COORD_BITS-1:0] in_l3_x;
    input  wire [COORD_BITS-1:0] in_l3_y;
    input  wire                  in_cnn_valid;
    input  wire [COORD_BITS-1:0] in_cnn_cx;
    input  wire [COORD_BITS-1:0] in_cnn_cy;
    input  wire [AREA_BITS-1:0]  in_cnn_area;
    input  wire [SCORE_BITS-1:0] in_cnn_score;
    output wire                  out_valid;
    output wire [31:0]           out_epoch;
    output wire                  out_snn_valid;
    output wire [COORD_BITS-1:0] out_snn_x;
    output wire [COORD_BITS-1:0] out_snn_y;
    output wire [1:0]            out_jump;
    output wire                  out_fused_valid;
    output wire [COORD_BITS-1:0] out_fused_x;
    output wire [COORD_BITS-1:0] out_fused_y;
    output wire [2:0]            out_phase;
    output wire                  out_cnn_request;
    output wire [7:0]            out_suspect;
    output wire                  out_lock;

    reg        busy;
    reg        l4_start;
    reg [31:0] epoch_r;
    wire       accept = in_valid && !busy;
    wire       l4_done, l4_valid;
    wire [COORD_BITS-1:0] l4_x, l4_y;
    wire [1:0] l4_jump;
    wire       fus_done;

    assign in_ready = !busy;
    assign out_valid = fus_done;
    assign out_epoch = epoch_r;
    assign out_snn_valid = l4_valid;
    assign out_snn_x = l4_x;
    assign out_snn_y = l4_y;
    assign out_jump = l4_jump;

    // the input register: layer 4 and the fusion read it (they need stable inputs until done)
    reg                  l3_valid_r;
    reg [COORD_BITS-1:0] l3_row_r, l3_col_r, l3_x_r, l3_y_r;
    reg                  cnn_valid_r;
    reg [COORD_BITS-1:0] cnn_cx_r, cnn_cy_r;
    reg [AREA_BITS-1:0]  cnn_area_r;
    reg [SCORE_BITS-1:0] cnn_score_r;
    always @(posedge clk) begin
        l4_start <= accept;
        if (rst) begin
            busy <= 1'b0;
            l4_start <= 1'b0;
            epoch_r <= 32'd0;
            l3_valid_r <= 1'b0;
            l3_row_r <= '0;
            l3_col_r <= '0;
            l3_x_r <= '0;
            l3_y_r <= '0;
            cnn_valid_r <= 1'b0;
            cnn_cx_r <= '0;
            cnn_cy_r <= '0;
            cnn_area_r <= '0;
            cnn_score_r <= '0;
        end else if (accept) begin
            busy <= 1'b1;
            epoch_r <= in_epoch;
            l3_valid_r <= in_l3_valid;
            l3_row_r <= in_l3_row_bin;
            l3_col_r <= in_l3_col_bin;
            l3_x_r <= in_l3_x;
            l3_y_r <= in_l3_y;
            cnn_valid_r <= in_cnn_valid;
            cnn_cx_r <= in_cnn_cx;
            cnn_cy_r <= in_cnn_cy;
            cnn_area_r <= in_cnn_area;
            cnn_score_r <= in_cnn_score;
        end else if (fus_done) begin
            busy <= 1'b0;
        end
    end

    continuity u_continuity (
        .clk(clk), .rst(rst), .start(l4_start),
        .cfg_jump_bins_sq(cfg_jump_bins_sq), .cfg_hold_count(cfg_hold_count),
        .in_l3_valid(l3_valid_r), .in_l3_row_bin(l3_row_r), .in_l3_col_bin(l3_col_r),
        .in_l3_x(l3_x_r), .in_l3_y(l3_y_r),
        .done(l4_done), .out_valid(l4_valid), .out_x(l4_x), .out_y(l4_y), .out_jump(l4_jump)
    );

    fusion u_fusion (
        .clk(clk), .rst(rst), .start(l4_done), .in_epoch(epoch_r),
        .cfg_gate_px_sq(cfg_gate_px_sq), .cfg_confirm_count(cfg_confirm_count),
        .cfg_cnn_score_q(cfg_cnn_score_q), .cfg_near_area_px(cfg_near_area_px),
        .cfg_cnn_period_far(cfg_cnn_period_far), .cfg_cnn_period_near(cfg_cnn_period_near),
        .cfg_fusion_hold_max(cfg_fusion_hold_max),
        .in_snn_valid(l4_valid), .in_snn_x(l4_x), .in_snn_y(l4_y),
        .in_cnn_valid(cnn_valid_r), .in_cnn_cx(cnn_cx_r), .in_cnn_cy(cnn_cy_r),
        .in_cnn_area(cnn_area_r), .in_cnn_score(cnn_score_r),
        .done(fus_done), .out_fused_valid(out_fused_valid), .out_fused_x(out_fused_x),
        .out_fused_y(out_fused_y), .out_phase(out_phase), .out_cnn_request(out_cnn_request),
        .out_suspect(out_suspect), .out_lock(out_lock)
    );
endmodule
`default_nettype wire
