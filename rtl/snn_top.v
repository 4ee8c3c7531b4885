// snn_top: the event pipeline of Lele et al. 2022 on one clock: record FIFO, epoch controller,
// layer-1 line integrators (1V, 1H), threshold unit, depth memory, epoch-end scan (layers 2-3 and the
// array clear), epoch_tracker (layer 4 + fusion), result stream and status (docs/rtl.md).
//
// Input: the merged record stream of docs/fixed_point.md 1 (s_rec_*, record_fifo layout
// {lane3, lane2, lane1, lane0, t, kind}); never stalled, a record that finds the FIFO full is dropped
// and counted. Records are applied one per clock (EVENTs enter the layer-1 pipeline, which takes one
// event per clock without stalling). An epoch close (time mode: the head record's t reached the
// epoch end; count mode: after the EPOCH_EVENTS-th layer-1 event or a TICK) takes the fixed number
// of clocks given in docs/rtl.md (pymodel/snn/fifo_model.py has the same formula), during which
// records wait in the FIFO. Depth map: written through dw_* while st_idle, then a DEPTH record.
// Output: one m_res beat per closed epoch, the EPOCH_DTYPE record of pymodel/snn/records.py
// byte for byte (byte 0 = bits 7:0, little-endian fields); the core waits while m_res_ready is low.
// dbg_hist_rows / dbg_hist_cols hold the histograms of the last closed epoch until the next close
// starts (valid at the result handshake). Status: free-running counters, see the port list.
// Run-time configuration: the cfg_* inputs (docs/registers.md; snn_axil_top drives them from the
// active register set of axil_regs, whose reset values are snn_config.vh's localparams). They must
// change only while rst is high or at cfg_boundary, the clock of the result handshake: the closed
// epoch used the old values for all its records and its whole close, the next epoch uses the new.
// st_clear zeroes the status counters.
`default_nettype none
module snn_top (
    clk, rst,
    cfg_epoch_mode, cfg_epoch_us, cfg_epoch_events, cfg_polarity, cfg_binary_map,
    cfg_k_yaw, cfg_k_pitch, cfg_k_fwd_h, cfg_k_fwd_v, cfg_depth_lut,
    cfg_jump_bins_sq, cfg_hold_count, cfg_gate_px_sq, cfg_confirm_count, cfg_cnn_score_q, cfg_near_area_px,
    cfg_cnn_period_far, cfg_cnn_period_near, cfg_fusion_hold_max, cfg_boundary, st_clear,
    s_rec_valid, s_rec_ready, s_rec_data,
    dw_valid, dw_row, dw_cblk, dw_codes,
    m_res_valid, m_res_ready, m_res_data,
    dbg_hist_rows, dbg_hist_cols,
    st_init_done, st_idle, st_events_in, st_events_dropped, st_records_dropped, st_events_invalid,
    st_cnn_overwritten, st_epochs, st_epoch_end_cycles, st_fifo_level, st_block_rows, st_block_cols
);
`include "snn_config.vh"
`include "snn_geometry.vh"
    localparam integer REC_BITS = 3 + T_BITS + 4 * LANE_BITS;
    localparam integer RES_BITS = 440;  // EPOCH_DTYPE.itemsize * 8
    localparam integer CB = COUNTER_BITS;
    localparam integer NQ = DEPTH_LUT_N;
    input  wire                     clk;
    input  wire                     rst;
    input  wire                     cfg_epoch_mode;    // 0 time, 1 count
    input  wire [23:0]              cfg_epoch_us;
    input  wire [23:0]              cfg_epoch_events;
    input  wire [1:0]               cfg_polarity;      // bit 0 ON, bit 1 OFF events into layer 1
    input  wire                     cfg_binary_map;    // used in a BINARY_MAP build only
    input  wire [GAIN_BITS-2:0]     cfg_k_yaw;
    input  wire [GAIN_BITS-2:0]     cfg_k_pitch;
    input  wire [GAIN_BITS-2:0]     cfg_k_fwd_h;
    input  wire [GAIN_BITS-2:0]     cfg_k_fwd_v;
    input  wire [NQ*DEPTH_LUT_BITS-1:0] cfg_depth_lut;
    input  wire [31:0]              cfg_jump_bins_sq;
    input  wire [1:0]               cfg_hold_count;
    input  wire [31:0]              cfg_gate_px_sq;
    input  wire [7:0]               cfg_confirm_count;
    input  wire [SCORE_BITS:0]      cfg_cnn_score_q;
    input  wire [31:0]              cfg_near_area_px;
    input  wire [16:0]              cfg_cnn_period_far;
    input  wire [16:0]              cfg_cnn_period_near;
    input  wire [15:0]              cfg_fusion_hold_max;
    output wire                     cfg_boundary;      // epoch boundary: new cfg_* may be applied now
    input  wire                     st_clear;          // zero the status counters
    input  wire                     s_rec_valid;
    output wire                     s_rec_ready;
    input  wire [REC_BITS-1:0]      s_rec_data;
    input  wire                     dw_valid;
    input  wire [15:0]              dw_row;
    input  wire [15:0]              dw_cblk;
    input  wire [BC*8-1:0]          dw_codes;
    output wire                     m_res_valid;
    input  wire                     m_res_ready;
    output wire [RES_BITS-1:0]      m_res_data;
    output wire [ROW_BINS*16-1:0]   dbg_hist_rows;
    output wire [COL_BINS*16-1:0]   dbg_hist_cols;
    output wire                     st_init_done;     // the power-up clear of all memories is over
    output wire                     st_idle;          // nothing queued or in flight: depth writes allowed
    output reg  [31:0]              st_events_in;     // EVENT records taken into the FIFO
    output reg  [31:0]              st_events_dropped;  // EVENT records dropped (FIFO full)
    output reg  [31:0]              st_records_dropped; // records of any kind dropped
    output reg  [31:0]              st_events_invalid;  // EVENTs outside the sensor
    output reg  [31:0]              st_cnn_overwritten; // CNN records replaced in the same epoch
    output reg  [31:0]              st_epochs;          // closed epochs
    output reg  [31:0]              st_epoch_end_cycles;  // clocks of the last epoch close
    output wire [16:0]              st_fifo_level;      // records waiting in the FIFO's block RAM
    output wire [15:0]              st_block_rows;      // BR (geometry of the depth write port)
    output wire [15:0]              st_block_cols;      // BC

    assign st_block_rows = BR[15:0];
    assign st_block_cols = BC[15:0];

    // ---- input FIFO --------------------------------------------------------------------
    wire                fifo_valid;
    wire                fifo_ready;
    wire [REC_BITS-1:0] fifo_data;
    wire                push_ok, push_drop, fifo_empty;
    record_fifo u_fifo (
        .clk(clk), .rst(rst), .s_valid(s_rec_valid), .s_ready(s_rec_ready), .s_data(s_rec_data),
        .m_valid(fifo_valid), .m_ready(fifo_ready), .m_data(fifo_data),
        .push_ok(push_ok), .push_drop(push_drop), .empty(fifo_empty),
        .level(st_fifo_level)
    );
    wire [2:0]  in_kind = s_rec_data[2:0];
    wire [2:0]  kind = fifo_data[2:0];
    wire [31:0] rec_t = fifo_data[34:3];
    wire [15:0] lane0 = fifo_data[50:35];
    wire [15:0] lane1 = fifo_data[66:51];
    wire [15:0] lane2 = fifo_data[82:67];
    wire [15:0] lane3 = fifo_data[98:83];

    // ---- controller ----------------------------------------------------------------------
    localparam [2:0] S_INIT = 3'd0, S_INIT_WAIT = 3'd1, S_RUN = 3'd2, S_CLOSE = 3'd3, S_THR = 3'd4,
                     S_SCAN = 3'd5, S_TRK = 3'd6, S_OUT = 3'd7;
    reg [2:0]  state;
    reg [32:0] epoch_start;     // time mode: start of the open epoch (sum of the closed epochs' lengths)
    reg [31:0] epoch_id;
    reg [31:0] n_l1;            // layer-1 events of the open epoch
    reg signed [31:0] sum_yaw, sum_pitch;
    reg [31:0] n_imu;
    reg signed [15:0] speed;
    reg        cnn_pend;
    reg [15:0] cnn_l0, cnn_l1, cnn_l2, cnn_l3;
    reg signed [15:0] speed_out;  // the speed the thresholds of the closing epoch use
    reg [31:0] close_t;         // count mode: t of the record that closes the epoch
    reg [31:0] close_cycles;

    wire [32:0] epoch_end = epoch_start + {9'd0, cfg_epoch_us};
    wire time_close = !cfg_epoch_mode && fifo_valid && ({1'b0, rec_t} >= epoch_end);
    wire pop = (state == S_RUN) && fifo_valid && !time_close;
    assign fifo_ready = pop;

    wire is_event = kind == KIND_EVENT;
    wire in_range = ({16'd0, lane0} < WIDTH) && ({16'd0, lane1} < HEIGHT);
    // authors_compat reads both polarities (its map rule): the polarity register is fixed there
    wire pol_ok = (AUTHORS_COMPAT != 0) || (lane2[0] ? cfg_polarity[0] : cfg_polarity[1]);
    wire l1_event = pop && is_event && in_range && pol_ok;
    wire count_close = cfg_epoch_mode && pop &&
                       ((kind == KIND_TICK) || (l1_event && (n_l1 + 1 == {8'd0, cfg_epoch_events})));

    // captured at the close
    reg [31:0] cap_epoch, cap_t_end, cap_n_l1;
    reg        cap_cnn;
    reg [15:0] cap_cx, cap_cy, cap_area, cap_score;

    wire        thr_done;
    wire signed [15:0] mean_yaw, mean_pitch;
    wire [15:0] f_v, f_h;
    wire [NQ*CB-1:0] thv_flat, thh_flat;
    wire        scan_done;
    wire        scan_init = (state == S_INIT);
    wire        scan_start = scan_init || thr_done;
    wire [31:0] n_sv, n_sh, n_s2;
    wire        l3_valid;
    wire [15:0] best_row, best_col;
    wire        trk_in_ready, trk_out_valid;
    // Waived (UNUSEDSIGNAL): the tracker echoes the epoch id; the core keeps its own copy.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [31:0] trk_epoch;
    /* verilator lint_on UNUSEDSIGNAL */
    wire        trk_snn_valid, trk_fused_valid, trk_cnn_request, trk_lock;
    wire [15:0] trk_snn_x, trk_snn_y, trk_fused_x, trk_fused_y;
    wire [1:0]  trk_jump;
    wire [2:0]  trk_phase;
    wire [7:0]  trk_suspect;

    assign st_init_done = (state != S_INIT) && (state != S_INIT_WAIT);
    reg [7:0] recent_pops;  // layer-1 pipeline still busy with an event popped in the last 8 clocks
    assign st_idle = (state == S_RUN) && fifo_empty && (recent_pops == 8'd0);

    always @(posedge clk) begin
        if (rst) begin
            state <= S_INIT;
            epoch_start <= 33'd0;
            epoch_id <= 32'd0;
            n_l1 <= 32'd0;
            sum_yaw <= 32'sd0;
            sum_pitch <= 32'sd0;
            n_imu <= 32'd0;
            speed <= 16'sd0;
            cnn_pend <= 1'b0;
            close_t <= 32'd0;
            close_cycles <= 32'd0;
            recent_pops <= 8'd0;
            st_events_invalid <= 32'd0;
            st_cnn_overwritten <= 32'd0;
            st_epochs <= 32'd0;
            st_epoch_end_cycles <= 32'd0;
        end else begin
            recent_pops <= {recent_pops[6:0], pop};
            case (state)
                S_INIT: state <= S_INIT_WAIT;
                S_INIT_WAIT: if (scan_done) state <= S_RUN;
                S_RUN: begin
                    if (time_close) state <= S_CLOSE;
                    if (pop) begin
                        if (count_close) begin
                            state <= S_CLOSE;
                            close_t <= rec_t;
                        end
                        case (kind)
                            KIND_EVENT: begin
                                if (!in_range) st_events_invalid <= st_events_invalid + 1'b1;
                                if (l1_event) n_l1 <= n_l1 + 1'b1;
                            end
                            KIND_IMU: begin
                                sum_yaw <= sum_yaw + {{16{lane0[15]}}, lane0};
                                sum_pitch <= sum_pitch + {{16{lane1[15]}}, lane1};
                                n_imu <= n_imu + 1'b1;
                            end
                            KIND_VEL: speed <= lane0;
                            KIND_CNN: begin
                                if (cnn_pend) st_cnn_overwritten <= st_cnn_overwritten + 1'b1;
                                cnn_pend <= 1'b1;
                                cnn_l0 <= lane0;
                                cnn_l1 <= lane1;
                                cnn_l2 <= lane2;
                                cnn_l3 <= lane3;
                            end
                            default: ;
                        endcase
                    end
                end
                S_CLOSE: begin
                    cap_epoch <= epoch_id;
                    cap_t_end <= cfg_epoch_mode ? close_t : epoch_end[31:0];
                    cap_n_l1 <= n_l1;
                    speed_out <= speed;
                    cap_cnn <= cnn_pend;
                    cap_cx <= cnn_l0;
                    cap_cy <= cnn_l1;
                    cap_area <= cnn_l2;
                    cap_score <= cnn_l3;
                    n_l1 <= 32'd0;
                    sum_yaw <= 32'sd0;
                    sum_pitch <= 32'sd0;
                    n_imu <= 32'd0;
                    cnn_pend <= 1'b0;
                    state <= S_THR;
                end
                S_THR: if (thr_done) state <= S_SCAN;
                S_SCAN: if (scan_done) state <= S_TRK;
                S_TRK: if (trk_out_valid) state <= S_OUT;
                default: if (m_res_ready) begin  // S_OUT
                    state <= S_RUN;
                    epoch_id <= epoch_id + 1'b1;
                    epoch_start <= epoch_end;
                    st_epochs <= st_epochs + 1'b1;
                    st_epoch_end_cycles <= close_cycles + 1'b1;
                end
            endcase
            if (state == S_RUN) close_cycles <= 32'd0;
            else close_cycles <= close_cycles + 1'b1;
            if (st_clear) begin
                st_events_invalid <= 32'd0;
                st_cnn_overwritten <= 32'd0;
                st_epochs <= 32'd0;
                st_epoch_end_cycles <= 32'd0;
            end
        end
    end
    assign cfg_boundary = (state == S_OUT) && m_res_ready;

    // input counters (the write side of the FIFO)
    always @(posedge clk) begin
        if (rst) begin
            st_events_in <= 32'd0;
            st_events_dropped <= 32'd0;
            st_records_dropped <= 32'd0;
        end else if (st_clear) begin
            st_events_in <= 32'd0;
            st_events_dropped <= 32'd0;
            st_records_dropped <= 32'd0;
        end else begin
            if (push_ok && in_kind == KIND_EVENT) st_events_in <= st_events_in + 1'b1;
            if (push_drop && in_kind == KIND_EVENT) st_events_dropped <= st_events_dropped + 1'b1;
            if (push_drop) st_records_dropped <= st_records_dropped + 1'b1;
        end
    end

    // ---- layer-1 event decode: coordinates -> (block, offset) by comparisons ---------------
    // split(v) = {v / d, v mod d} for v < n * d, without a divider
    function automatic [31:0] split(input [15:0] v, input integer d, input integer n);
        integer k;
        reg [15:0] q, base;
        begin
            q = 16'd0;
            base = 16'd0;
            for (k = 1; k < n; k = k + 1)
                if ({16'd0, v} >= k * d) begin
                    q = k[15:0];
                    base = k[15:0] * d[15:0];
                end
            split = {q, v - base};
        end
    endfunction
    // rb * NCB as shifts and adds
    function automatic [WA_BITS-1:0] times_ncb(input [15:0] rb);
        integer k;
        reg [31:0] acc;
        begin
            acc = 32'd0;
            for (k = 0; k < 16; k = k + 1)
                if (((NCB >> k) & 1) == 1) acc = acc + ({16'd0, rb} << k);
            times_ncb = acc[WA_BITS-1:0];
        end
    endfunction

    reg        d0_valid, d1_valid, d2_valid;
    // Waived (UNUSEDSIGNAL): the polarity matters only with authors_compat (d2_pol unused otherwise).
    /* verilator lint_off UNUSEDSIGNAL */
    reg        d0_pol, d1_pol, d2_pol;
    /* verilator lint_on UNUSEDSIGNAL */
    reg [15:0] d0_x, d0_y, d1_x, d1_y, d2_x, d2_y;
    reg [LI_BITS-1:0] d1_mr, d1_mc, d2_mr, d2_mc;
    reg [WA_BITS-1:0] d1_word, d2_word;
    // Waived (UNUSEDSIGNAL): split() returns 16-bit fields; only the block-sized low bits are used.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [31:0] sp_r = split(d0_y, BR, NRB);
    wire [31:0] sp_c = split(d0_x, BC, NCB);
    /* verilator lint_on UNUSEDSIGNAL */
    always @(posedge clk) begin
        if (rst) begin
            d0_valid <= 1'b0;
            d1_valid <= 1'b0;
            d2_valid <= 1'b0;
        end else begin
            d0_valid <= l1_event;
            d1_valid <= d0_valid;
            d2_valid <= d1_valid;
        end
        d0_x <= lane0;
        d0_y <= lane1;
        d0_pol <= lane2[0];
        d1_x <= d0_x;
        d1_y <= d0_y;
        d1_pol <= d0_pol;
        d1_mr <= sp_r[LI_BITS-1:0];
        d1_mc <= sp_c[LI_BITS-1:0];
        d1_word <= times_ncb(sp_r[31:16]) + sp_c[16 +: WA_BITS];
        d2_x <= d1_x;
        d2_y <= d1_y;
        d2_pol <= d1_pol;
        d2_mr <= d1_mr;
        d2_mc <= d1_mc;
        d2_word <= d1_word;
    end

    // ---- binary map: the per-pixel seen bit decides the event's weight (docs/fixed_point.md 3) ----
    // BR banks (row in block) x NWORDS words of BC bits, the layout of the depth memory: read on the
    // d1 edge, decided and written back in d2, with the same forwarding as the line integrators;
    // cleared with the counters by the epoch-end scan.
    wire ev_go;   // the event changes the counters (weight != 0)
    wire ev_dec;  // weight -1 (authors_compat: OFF on a seen pixel)
    wire               scan_en, clr_we;
    wire [WA_BITS-1:0] scan_raddr, clr_addr;
    generate
        if (BINARY_MAP != 0) begin : g_seen
            wire [BR*BC-1:0] cur_all;
            reg              seen_bit, go_r, dec_r, new_bit;
            integer bi;
            always @* begin
                seen_bit = 1'b0;
                for (bi = 0; bi < BR * BC; bi = bi + 1)
                    if (bi == {{(32 - LI_BITS){1'b0}}, d2_mr} * BC + {{(32 - LI_BITS){1'b0}}, d2_mc})
                        seen_bit = cur_all[bi];
                if (AUTHORS_COMPAT != 0) begin
                    go_r = d2_pol ? !seen_bit : seen_bit;
                    dec_r = !d2_pol;
                    new_bit = d2_pol;
                end else begin
                    go_r = !seen_bit;
                    dec_r = 1'b0;
                    new_bit = 1'b1;
                end
            end
            // authors_compat needs the map (its -1 rule): there it is always on
            wire bm_on = cfg_binary_map || (AUTHORS_COMPAT != 0);
            assign ev_go = !bm_on || go_r;
            assign ev_dec = bm_on && dec_r;
            genvar sb, sl;
            for (sb = 0; sb < BR; sb = sb + 1) begin : g_bank
                localparam [LI_BITS-1:0] SBI = sb;
                reg [BC-1:0] smem [0:NWORDS-1];
                reg [BC-1:0] srd;
                reg          last_we;
                reg [WA_BITS-1:0] last_wa;
                reg [BC-1:0] last_wd;
                wire [BC-1:0] cur = (last_we && last_wa == d2_word) ? last_wd : srd;
                wire [BC-1:0] nxt;
                for (sl = 0; sl < BC; sl = sl + 1) begin : g_lane
                    localparam [LI_BITS-1:0] SLI = sl;
                    assign nxt[sl] = (d2_mc == SLI) ? new_bit : cur[sl];
                end
                wire ev_we = d2_valid && bm_on && go_r && (d2_mr == SBI);
                wire we = ev_we || clr_we;
                always @(posedge clk) begin
                    if (we) smem[clr_we ? clr_addr : d2_word] <= clr_we ? {BC{1'b0}} : nxt;
                    srd <= smem[d1_word];
                    last_we <= ev_we && !rst;
                    last_wa <= d2_word;
                    last_wd <= nxt;
                end
                assign cur_all[sb*BC +: BC] = cur;
            end
        end else begin : g_count
            assign ev_go = 1'b1;
            assign ev_dec = 1'b0;
            wire unused_bm = cfg_binary_map;  // no seen-bit memory in this build
        end
    endgenerate

    // ---- memories ------------------------------------------------------------------------
    wire [BR*BC*CB-1:0] v_rdata, h_rdata;
    wire [BR*BC*DEPTH_BITS-1:0] d_rdata;

    line_integrator #(.ALONG_IS_ROW(1)) u_l1v (
        .clk(clk), .rst(rst),
        .ev_valid(d2_valid && ev_go), .ev_dec(ev_dec), .ev_a(d2_y), .ev_ma(d2_mr), .ev_mx(d2_mc),
        .ev_word(d2_word),
        .scan_en(scan_en), .scan_raddr(scan_raddr), .clr_we(clr_we), .clr_addr(clr_addr),
        .scan_rdata(v_rdata)
    );
    line_integrator #(.ALONG_IS_ROW(0)) u_l1h (
        .clk(clk), .rst(rst),
        .ev_valid(d2_valid && ev_go), .ev_dec(ev_dec), .ev_a(d2_x), .ev_ma(d2_mc), .ev_mx(d2_mr),
        .ev_word(d2_word),
        .scan_en(scan_en), .scan_raddr(scan_raddr), .clr_we(clr_we), .clr_addr(clr_addr),
        .scan_rdata(h_rdata)
    );
    depth_memory u_depth (
        .clk(clk), .dw_valid(dw_valid), .dw_row(dw_row), .dw_cblk(dw_cblk), .dw_codes(dw_codes),
        .scan_raddr(scan_raddr), .clr_we(clr_we && state == S_INIT_WAIT), .clr_addr(clr_addr),
        .scan_rdata(d_rdata)
    );

    // ---- thresholds, scan, tracker -----------------------------------------------------------
    threshold_unit u_thr (
        .clk(clk), .rst(rst), .start(state == S_CLOSE),
        .cfg_k_yaw(cfg_k_yaw), .cfg_k_pitch(cfg_k_pitch), .cfg_k_fwd_h(cfg_k_fwd_h), .cfg_k_fwd_v(cfg_k_fwd_v),
        .cfg_depth_lut(cfg_depth_lut),
        .sum_yaw(sum_yaw), .sum_pitch(sum_pitch), .n_imu(n_imu), .speed(speed),
        .done(thr_done), .mean_yaw(mean_yaw), .mean_pitch(mean_pitch), .f_v(f_v), .f_h(f_h),
        .thv_flat(thv_flat), .thh_flat(thh_flat)
    );

    epoch_scan u_scan (
        .clk(clk), .rst(rst), .start(scan_start), .empty(cap_n_l1 == 32'd0), .init(scan_init),
        .thv_flat(thv_flat), .thh_flat(thh_flat), .v_rdata(v_rdata), .h_rdata(h_rdata), .d_rdata(d_rdata),
        .scan_en(scan_en), .scan_raddr(scan_raddr), .clr_we(clr_we), .clr_addr(clr_addr),
        .done(scan_done), .n_sv(n_sv), .n_sh(n_sh), .n_s2(n_s2), .l3_valid(l3_valid),
        .best_row(best_row), .best_col(best_col),
        .hist_rows_flat(dbg_hist_rows), .hist_cols_flat(dbg_hist_cols)
    );

    function automatic [15:0] bin_to_px(input [15:0] b, input integer dim);
        integer k;
        reg [15:0] p;
        begin
            p = 16'd0;
            for (k = 0; k < 16; k = k + 1)
                if (((POOL >> k) & 1) == 1) p = p + (b << k);
            if (AUTHORS_COMPAT != 0) bin_to_px = p;
            else if ({16'd0, p} + POOL / 2 > dim - 1) bin_to_px = dim[15:0] - 16'd1;
            else bin_to_px = p + POOL[16:1];
        end
    endfunction
    wire [15:0] l3_x = l3_valid ? bin_to_px(best_col, WIDTH) : 16'd0;
    wire [15:0] l3_y = l3_valid ? bin_to_px(best_row, HEIGHT) : 16'd0;

    epoch_tracker u_trk (
        .clk(clk), .rst(rst),
        .cfg_jump_bins_sq(cfg_jump_bins_sq), .cfg_hold_count(cfg_hold_count), .cfg_gate_px_sq(cfg_gate_px_sq),
        .cfg_confirm_count(cfg_confirm_count), .cfg_cnn_score_q(cfg_cnn_score_q),
        .cfg_near_area_px(cfg_near_area_px), .cfg_cnn_period_far(cfg_cnn_period_far),
        .cfg_cnn_period_near(cfg_cnn_period_near), .cfg_fusion_hold_max(cfg_fusion_hold_max),
        .in_valid(state == S_SCAN && scan_done && trk_in_ready), .in_ready(trk_in_ready), .in_epoch(cap_epoch),
        .in_l3_valid(l3_valid), .in_l3_row_bin(best_row), .in_l3_col_bin(best_col),
        .in_l3_x(l3_x), .in_l3_y(l3_y),
        .in_cnn_valid(cap_cnn), .in_cnn_cx(cap_cx), .in_cnn_cy(cap_cy), .in_cnn_area(cap_area),
        .in_cnn_score(cap_score),
        .out_valid(trk_out_valid), .out_epoch(trk_epoch),
        .out_snn_valid(trk_snn_valid), .out_snn_x(trk_snn_x), .out_snn_y(trk_snn_y), .out_jump(trk_jump),
        .out_fused_valid(trk_fused_valid), .out_fused_x(trk_fused_x), .out_fused_y(trk_fused_y),
        .out_phase(trk_phase), .out_cnn_request(trk_cnn_request), .out_suspect(trk_suspect),
        .out_lock(trk_lock)
    );

    // ---- result (EPOCH_DTYPE, little-endian: the first field in the low bits) ----------------
    assign m_res_valid = (state == S_OUT);
    assign m_res_data = {
        7'd0, trk_lock, trk_suspect, 7'd0, trk_cnn_request, 5'd0, trk_phase,
        trk_fused_y, trk_fused_x, 7'd0, trk_fused_valid, 7'd0, cap_cnn,
        6'd0, trk_jump, trk_snn_y, trk_snn_x, 7'd0, trk_snn_valid,
        l3_y, l3_x, 7'd0, l3_valid,
        speed_out, mean_pitch, mean_yaw, f_h, f_v,
        n_s2, n_sh, n_sv, cap_n_l1, cap_t_end, cap_epoch
    };
endmodule
`default_nettype wire
