// threshold_unit: per-epoch ego-motion thresholds F_V, F_H and the per-depth-code count thresholds.
//
// At an epoch close (start) it takes the epoch's IMU sums and count and the latest speed, and
// computes (docs/fixed_point.md 4): the means trunc(sum / n) with two 32-cycle restoring dividers
// on the magnitudes (the previous means are kept when n = 0), the four flow terms (K * raw) >>> 16
// on ONE time-shared 25 x 16 multiplier (one DSP48, four clocks), F = sat(|rot| + |fwd|, 0, 65535),
// and for every stored depth code q the integer threshold theta(q) = (F + LUT[q]) >> 8, clipped to
// COUNTER_MAX (a count of at most COUNTER_MAX exceeds theta iff it exceeds the clipped value), so the
// scan needs a 16-entry table per direction, not a per-pixel exponential. Fixed latency:
// done pulses THR_LATENCY = 43 edges after the start edge, independent of the data.
// The gains cfg_k_* and the depth-term table cfg_depth_lut are run-time inputs (the active register
// set of axil_regs, constant during a close); snn_config.vh's K_* and DEPTH_LUT_FLAT are their resets.
`default_nettype none
module threshold_unit (
    clk, rst, start,
    cfg_k_yaw, cfg_k_pitch, cfg_k_fwd_h, cfg_k_fwd_v, cfg_depth_lut,
    sum_yaw, sum_pitch, n_imu, speed,
    done, mean_yaw, mean_pitch, f_v, f_h, thv_flat, thh_flat
);
`include "snn_config.vh"
    localparam integer NQ = DEPTH_LUT_N;
    localparam integer CB = COUNTER_BITS;
    input  wire               clk;
    input  wire               rst;
    input  wire               start;
    input  wire [GAIN_BITS-2:0] cfg_k_yaw;
    input  wire [GAIN_BITS-2:0] cfg_k_pitch;
    input  wire [GAIN_BITS-2:0] cfg_k_fwd_h;
    input  wire [GAIN_BITS-2:0] cfg_k_fwd_v;
    input  wire [NQ*DEPTH_LUT_BITS-1:0] cfg_depth_lut;  // entry q in bits q*DEPTH_LUT_BITS +: DEPTH_LUT_BITS
    input  wire signed [31:0] sum_yaw;
    input  wire signed [31:0] sum_pitch;
    input  wire [31:0]        n_imu;
    input  wire signed [15:0] speed;
    output reg                done;
    output reg signed [15:0]  mean_yaw;
    output reg signed [15:0]  mean_pitch;
    output reg [15:0]         f_v;
    output reg [15:0]         f_h;
    output reg [NQ*CB-1:0]    thv_flat;
    output reg [NQ*CB-1:0]    thh_flat;

    localparam [3:0] S_IDLE = 4'd0, S_DIV = 4'd1, S_MEAN = 4'd2, S_MUL = 4'd3, S_SUM = 4'd4,
                     S_THETA = 4'd5;
    reg [3:0]  state;
    reg [5:0]  cnt;
    // dividers (magnitudes)
    reg [31:0] n_r;
    reg        neg_y, neg_p, have_imu;
    // Waived (UNUSEDSIGNAL): quo[31] (|mean| < 2^15), rem[32] (the remainder is < n), prod[15:0]
    // (shifted out by >>> 16) and s[7:0] of theta() (the floor): bits that exist only for the width.
    /* verilator lint_off UNUSEDSIGNAL */
    reg [31:0] dvd_y, dvd_p, quo_y, quo_p;
    reg [32:0] rem_y, rem_p;
    wire [32:0] sh_y = {rem_y[31:0], dvd_y[31]};
    wire [32:0] sh_p = {rem_p[31:0], dvd_p[31]};
    wire        ge_y = sh_y >= {1'b0, n_r};
    wire        ge_p = sh_p >= {1'b0, n_r};
    // the shared multiplier
    reg  [23:0]        mul_k;
    reg  signed [15:0] mul_x;
    reg  signed [40:0] prod;
    /* verilator lint_on UNUSEDSIGNAL */
    wire signed [24:0] flow = prod[40:16];  // (K * raw) >>> 16
    wire [24:0]        flow_abs = flow[24] ? 25'd0 - flow : flow;
    reg  [25:0]        acc_h, acc_v;
    reg  signed [15:0] spd_r;

    always @* begin
        case (cnt[1:0])
            2'd0: begin mul_k = {1'b0, cfg_k_yaw};   mul_x = mean_yaw;   end
            2'd1: begin mul_k = {1'b0, cfg_k_fwd_h}; mul_x = spd_r;      end
            2'd2: begin mul_k = {1'b0, cfg_k_pitch}; mul_x = mean_pitch; end
            default: begin mul_k = {1'b0, cfg_k_fwd_v}; mul_x = spd_r;   end
        endcase
    end

    /* verilator lint_off UNUSEDSIGNAL */
    function automatic [CB-1:0] theta(input [15:0] f, input [DEPTH_LUT_BITS-1:0] term);
        reg [16:0] s;
        begin
            s = {1'b0, f} + {{(17 - DEPTH_LUT_BITS){1'b0}}, term};
            theta = ({23'd0, s[16:8]} >= COUNTER_MAX) ? COUNTER_MAX[CB-1:0] : s[8+CB-1:8];
        end
    endfunction
    /* verilator lint_on UNUSEDSIGNAL */

    integer q;
    always @(posedge clk) begin
        done <= 1'b0;
        if (rst) begin
            state <= S_IDLE;
            cnt <= 6'd0;
            mean_yaw <= 16'sd0;
            mean_pitch <= 16'sd0;
            f_v <= 16'd0;
            f_h <= 16'd0;
            thv_flat <= '0;
            thh_flat <= '0;
        end else begin
            case (state)
                S_IDLE: if (start) begin
                    n_r <= n_imu;
                    have_imu <= n_imu != 32'd0;
                    neg_y <= sum_yaw[31];
                    neg_p <= sum_pitch[31];
                    dvd_y <= sum_yaw[31] ? 32'd0 - sum_yaw : sum_yaw;
                    dvd_p <= sum_pitch[31] ? 32'd0 - sum_pitch : sum_pitch;
                    rem_y <= 33'd0;
                    rem_p <= 33'd0;
                    spd_r <= speed;
                    cnt <= 6'd0;
                    state <= S_DIV;
                end
                S_DIV: begin
                    rem_y <= ge_y ? sh_y - {1'b0, n_r} : sh_y;
                    rem_p <= ge_p ? sh_p - {1'b0, n_r} : sh_p;
                    quo_y <= {quo_y[30:0], ge_y};
                    quo_p <= {quo_p[30:0], ge_p};
                    dvd_y <= {dvd_y[30:0], 1'b0};
                    dvd_p <= {dvd_p[30:0], 1'b0};
                    cnt <= cnt + 1'b1;
                    if (cnt == 6'd31) state <= S_MEAN;
                end
                S_MEAN: begin
                    if (have_imu) begin
                        mean_yaw <= neg_y ? 16'd0 - quo_y[15:0] : quo_y[15:0];
                        mean_pitch <= neg_p ? 16'd0 - quo_p[15:0] : quo_p[15:0];
                    end
                    cnt <= 6'd0;
                    state <= S_MUL;
                end
                S_MUL: begin
                    // edge cnt: product of term cnt; edge cnt + 1: accumulate it
                    prod <= $signed({1'b0, mul_k}) * mul_x;
                    if (cnt == 6'd1) acc_h <= {1'b0, flow_abs};
                    if (cnt == 6'd2) acc_h <= acc_h + {1'b0, flow_abs};
                    if (cnt == 6'd3) acc_v <= {1'b0, flow_abs};
                    cnt <= cnt + 1'b1;
                    if (cnt == 6'd3) state <= S_SUM;
                end
                S_SUM: begin
                    acc_v <= acc_v + {1'b0, flow_abs};
                    state <= S_THETA;
                    cnt <= 6'd0;
                end
                default: begin  // S_THETA
                    if (cnt == 6'd0) begin
                        f_h <= (acc_h > 26'd65535) ? 16'hFFFF : acc_h[15:0];
                        f_v <= (acc_v > 26'd65535) ? 16'hFFFF : acc_v[15:0];
                        cnt <= 6'd1;
                    end else begin
                        for (q = 0; q < NQ; q = q + 1) begin
                            thv_flat[q*CB +: CB] <= theta(f_v, cfg_depth_lut[q*DEPTH_LUT_BITS +: DEPTH_LUT_BITS]);
                            thh_flat[q*CB +: CB] <= theta(f_h, cfg_depth_lut[q*DEPTH_LUT_BITS +: DEPTH_LUT_BITS]);
                        end
                        done <= 1'b1;
                        state <= S_IDLE;
                    end
                end
            endcase
        end
    end
endmodule
`default_nettype wire
