// fusion: the spatio-temporal filter that merges the SNN (layer-4) and CNN positions, once per epoch
// (docs/fixed_point.md section 7, golden model pymodel/snn/fusion.py).
//
// A CNN result applied at this epoch end sets or clears the lock first (it is of an older frame).
// Then the SNN position is either confirmed by the temporal filter (no lock: `suspect` counts SNN
// positions that stay within the gate of the previous epoch's SNN position) or accepted by the
// spatial gate around the locked CNN position. Without a new source the fused position is held for
// FUSION_HOLD_MAX epochs. Finally the CNN request: confirm on demand (suspect == CONFIRM_COUNT) or
// every CNN_PERIOD_FAR / CNN_PERIOD_NEAR epochs depending on the last box area.
//
// Only one squared distance is needed per epoch (to the previous SNN position without a lock, to
// the CNN position with one), so a single sum_sq_seq squares the two 16-bit coordinate differences
// in 2*COORD_BITS cycles with no DSP. The differences are taken over the full 16-bit coordinates,
// so d2 (33 bits) is exact even for a CNN centre outside the image, as in the golden model.
//
// Timing: start is sampled on edge 0 (step 1 is applied on that edge); the in_* inputs must stay
// stable from then until done (epoch_tracker holds them: its input register and the layer-4
// outputs). done is high for the one cycle after edge FUSION_LATENCY = 2 * COORD_BITS + 1, when
// steps 2-4 have been applied; out_* hold the result until the next done. Do not start again before
// done. Only the low 16 bits of the epoch id matter (the periodic request is a mask).
// The cfg_* inputs are run-time constants (docs/registers.md); they must not change before done.
`default_nettype none
module fusion (
    clk, rst, start, in_epoch,
    cfg_gate_px_sq, cfg_confirm_count, cfg_cnn_score_q, cfg_near_area_px, cfg_cnn_period_far,
    cfg_cnn_period_near, cfg_fusion_hold_max,
    in_snn_valid, in_snn_x, in_snn_y,
    in_cnn_valid, in_cnn_cx, in_cnn_cy, in_cnn_area, in_cnn_score,
    done, out_fused_valid, out_fused_x, out_fused_y, out_phase, out_cnn_request, out_suspect, out_lock
);
`include "snn_config.vh"
    localparam integer D2_BITS = 2 * COORD_BITS + 1;

    input  wire                  clk;
    input  wire                  rst;
    input  wire                  start;
    input  wire [31:0]           in_epoch;
    // run-time constants (the active register set; reset values GATE_PX_SQ ... in snn_config.vh)
    input  wire [31:0]           cfg_gate_px_sq;
    input  wire [7:0]            cfg_confirm_count;
    input  wire [SCORE_BITS:0]   cfg_cnn_score_q;
    input  wire [31:0]           cfg_near_area_px;
    input  wire [16:0]           cfg_cnn_period_far;   // powers of two <= 65536 (axil_regs refuses others)
    input  wire [16:0]           cfg_cnn_period_near;
    input  wire [15:0]           cfg_fusion_hold_max;
    input  wire                  in_snn_valid;
    input  wire [COORD_BITS-1:0] in_snn_x;
    input  wire [COORD_BITS-1:0] in_snn_y;
    input  wire                  in_cnn_valid;
    input  wire [COORD_BITS-1:0] in_cnn_cx;
    input  wire [COORD_BITS-1:0] in_cnn_cy;
    input  wire [AREA_BITS-1:0]  in_cnn_area;
    input  wire [SCORE_BITS-1:0] in_cnn_score;
    output reg                   done;
    output wire                  out_fused_valid;
    output wire [COORD_BITS-1:0] out_fused_x;
    output wire [COORD_BITS-1:0] out_fused_y;
    output reg  [2:0]            out_phase;
    output reg                   out_cnn_request;
    output wire [7:0]            out_suspect;
    output wire                  out_lock;

    // ---- state (FusionState) -----------------------------------------------------------------
    reg [7:0]            suspect;
    reg                  lock;
    reg [COORD_BITS-1:0] cnn_x, cnn_y;
    reg [AREA_BITS-1:0]  area;
    reg                  prev_valid;
    reg [COORD_BITS-1:0] prev_x, prev_y;
    reg                  fused_valid;
    reg [COORD_BITS-1:0] fused_x, fused_y;
    reg [15:0]           age;
    // whether step 1 produced a source (phase CNN) this epoch
    reg                  cnn_src;
    wire                 snn_valid = in_snn_valid;
    wire [COORD_BITS-1:0] snn_x = in_snn_x;
    wire [COORD_BITS-1:0] snn_y = in_snn_y;

    assign out_fused_valid = fused_valid;
    assign out_fused_x = fused_x;
    assign out_fused_y = fused_y;
    assign out_suspect = suspect;
    assign out_lock = lock;

    // ---- step 1, applied on the start edge, and the operands of the one squared distance --------
    wire [SCORE_BITS:0] SCORE_Q = cfg_cnn_score_q;
    wire cnn_accept = in_cnn_valid && ({1'b0, in_cnn_score} > SCORE_Q);
    wire lock_n = in_cnn_valid ? cnn_accept : lock;
    wire [COORD_BITS-1:0] ref_x = lock_n ? (cnn_accept ? in_cnn_cx : cnn_x) : prev_x;
    wire [COORD_BITS-1:0] ref_y = lock_n ? (cnn_accept ? in_cnn_cy : cnn_y) : prev_y;
    wire [COORD_BITS-1:0] dx = (in_snn_x >= ref_x) ? in_snn_x - ref_x : ref_x - in_snn_x;
    wire [COORD_BITS-1:0] dy = (in_snn_y >= ref_y) ? in_snn_y - ref_y : ref_y - in_snn_y;

    wire               sq_busy, sq_done;
    wire [D2_BITS-1:0] d2;
    sum_sq_seq #(.W(COORD_BITS)) u_sq (
        .clk(clk), .rst(rst), .start(start), .a(dx), .b(dy),
        .busy(sq_busy), .done(sq_done), .sum(d2)
    );

    // ---- steps 2-4 (combinational from the state after step 1 and d2) --------------------------
    localparam integer PERIOD_BITS = 16;  // periods up to 65536: the request test is a 16-bit mask
    wire [D2_BITS-1:0] GATE = {{(D2_BITS - 32){1'b0}}, cfg_gate_px_sq};
    wire [8:0]  CONFIRM = {1'b0, cfg_confirm_count};
    wire [15:0] HOLD_MAX = cfg_fusion_hold_max;
    wire [31:0] NEAR_AREA = cfg_near_area_px;
    // Waived (UNUSEDSIGNAL): bit 16 of period - 1 is 0 for every period <= 65536.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [16:0] mask_near17 = cfg_cnn_period_near - 17'd1;
    wire [16:0] mask_far17 = cfg_cnn_period_far - 17'd1;
    /* verilator lint_on UNUSEDSIGNAL */
    wire [PERIOD_BITS-1:0] MASK_NEAR = mask_near17[PERIOD_BITS-1:0];
    wire [PERIOD_BITS-1:0] MASK_FAR = mask_far17[PERIOD_BITS-1:0];
    wire [PERIOD_BITS-1:0] epoch_lo = in_epoch[PERIOD_BITS-1:0];
    wire       in_gate = d2 <= GATE;
    wire       near = (AUTHORS_COMPAT != 0) || (prev_valid && in_gate);
    wire [8:0] s9 = {1'b0, suspect};
    wire [8:0] s_dec = (suspect == 8'd0) ? 9'd0 : s9 - 9'd1;
    reg  [8:0] s_new;
    reg        snn_src;
    reg  [2:0] phase_snn;
    always @* begin
        s_new = s9;
        snn_src = 1'b0;
        phase_snn = PHASE_NONE;
        if (snn_valid) begin
            if (!lock) begin
                s_new = near ? s9 + 9'd1 : s_dec;
                if (s_new > CONFIRM) begin
                    snn_src = 1'b1;
                    phase_snn = PHASE_SNN_CONFIRMED;
                end
            end else if (in_gate) begin
                snn_src = 1'b1;
                phase_snn = PHASE_SNN_GATED;
            end else begin
                s_new = s_dec;
            end
            if (s_new > CONFIRM + 9'd1) s_new = 9'd0;
        end
    end
    wire [15:0] age_inc = (age == 16'hFFFF) ? age : age + 16'd1;
    wire        expire = !cnn_src && !snn_src && (age_inc > HOLD_MAX);
    wire        valid_n = (cnn_src || snn_src) ? 1'b1 : (fused_valid && !expire);
    wire [PERIOD_BITS-1:0] mask = ({{(32 - AREA_BITS){1'b0}}, area} >= NEAR_AREA) ? MASK_NEAR : MASK_FAR;
    wire        request = (s_new == CONFIRM) || ((epoch_lo & mask) == '0);

    always @(posedge clk) begin
        done <= 1'b0;
        if (rst) begin
            suspect <= 8'd0;
            lock <= 1'b0;
            cnn_x <= '0;
            cnn_y <= '0;
            area <= '0;
            prev_valid <= 1'b0;
            prev_x <= '0;
            prev_y <= '0;
            fused_valid <= 1'b0;
            fused_x <= '0;
            fused_y <= '0;
            age <= 16'd0;
            cnn_src <= 1'b0;
            out_phase <= PHASE_NONE;
            out_cnn_request <= 1'b0;
        end else if (start) begin
            cnn_src <= cnn_accept;
            lock <= lock_n;
            if (cnn_accept) begin
                cnn_x <= in_cnn_cx;
                cnn_y <= in_cnn_cy;
                area <= in_cnn_area;
                fused_valid <= 1'b1;
                fused_x <= in_cnn_cx;
                fused_y <= in_cnn_cy;
                age <= 16'd0;
            end
        end else if (sq_done) begin
            done <= 1'b1;
            suspect <= s_new[7:0];
            prev_valid <= snn_valid;
            prev_x <= snn_valid ? snn_x : '0;
            prev_y <= snn_valid ? snn_y : '0;
            out_cnn_request <= request;
            fused_valid <= valid_n;
            if (snn_src) begin
                fused_x <= snn_x;
                fused_y <= snn_y;
                age <= 16'd0;
                out_phase <= phase_snn;
            end else if (cnn_src) begin
                out_phase <= PHASE_CNN;
            end else begin
                age <= age_inc;
                out_phase <= valid_n ? PHASE_HOLD : PHASE_NONE;
                if (!valid_n) begin
                    fused_x <= '0;
                    fused_y <= '0;
                end
            end
        end
    end

    wire unused_ok = &{1'b0, sq_busy, in_epoch[31:PERIOD_BITS]};
endmodule
`default_nettype wire
