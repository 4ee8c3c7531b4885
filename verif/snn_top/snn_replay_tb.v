// snn_replay_tb: snn_top with a file-driven record source and a result logger, for long replays.
//
// Testbench only (not synthesizable). The cocotb driver of tb_snn_top.py calls Python on every
// clock, which bounds a replay to a few thousand clocks per second; this harness does the same
// job in the simulator and leaves Python the comparison. The source plays +REPLAY_PLAN (one item
// per line, "<kind> <hex payload>": 0 = a record word, 1 = the first beat of a depth map, 2 = a
// further beat, payload {codes, cblk[15:0], row[15:0]}) under the rules of tb_snn_top.RecordDriver
// in "ready" mode: a record is offered while the FIFO level is at most FIFO_DEPTH - 2 and held
// until s_rec_ready; a depth map starts once the core is idle and 3 clocks after the last accepted
// record, then one beat per clock. The result sink is always ready from the first clock after go.
// +REPLAY_LOG gets one line per event, edges numbered from 1 at the first clock with go high:
// "A <edge>" an accepted record, "R <edge> <result> <hist_rows> <hist_cols>" a result handshake,
// "C <cycles>" st_epoch_end_cycles on the clock after it, "D <edge>" the end: the plan is played,
// +REPLAY_EPOCHS results arrived and the core is idle (done rises on the next clock; the sink and
// the logger keep running, and the log is flushed on every clock from then on).
// The cfg_* ports are snn_top's (driven by verif/common/cfg_ports.py), and the status the checks
// read are ports too: the Verilator build of this harness leaves out --public-flat-rw (every signal
// visible to VPI), which made the model several times slower, so only ports are visible.
`default_nettype none
module snn_replay_tb (
    clk, rst, go, done,
    st_init_done, st_events_in, st_events_dropped, st_records_dropped, st_epochs, st_block_rows, st_block_cols,
    cfg_epoch_mode, cfg_epoch_us, cfg_epoch_events, cfg_polarity, cfg_binary_map,
    cfg_k_yaw, cfg_k_pitch, cfg_k_fwd_h, cfg_k_fwd_v, cfg_depth_lut,
    cfg_jump_bins_sq, cfg_hold_count, cfg_gate_px_sq, cfg_confirm_count, cfg_cnn_score_q, cfg_near_area_px,
    cfg_cnn_period_far, cfg_cnn_period_near, cfg_fusion_hold_max, st_clear
);
`include "snn_config.vh"
`include "snn_geometry.vh"
    localparam integer REC_BITS = 3 + T_BITS + 4 * LANE_BITS;
    localparam integer RES_BITS = 440;  // EPOCH_DTYPE.itemsize * 8
    localparam integer NQ = DEPTH_LUT_N;
    localparam integer BEAT_BITS = BC * 8 + 32;
    localparam integer PW = (REC_BITS > BEAT_BITS) ? REC_BITS : BEAT_BITS;
    localparam [1:0] ITEM_REC = 2'd0, ITEM_BEAT_FIRST = 2'd1, ITEM_BEAT = 2'd2;
    /*verilator public_flat_rw_on*/  // the ports are all VPI sees (see above)
    input  wire                     clk;
    input  wire                     rst;
    input  wire                     go;
    output reg                      done;
    output wire                     st_init_done;       // snn_top's status, for the checks
    output wire [31:0]              st_events_in;
    output wire [31:0]              st_events_dropped;
    output wire [31:0]              st_records_dropped;
    output wire [31:0]              st_epochs;
    output wire [15:0]              st_block_rows;
    output wire [15:0]              st_block_cols;
    input  wire                     cfg_epoch_mode;
    input  wire [23:0]              cfg_epoch_us;
    input  wire [23:0]              cfg_epoch_events;
    input  wire [1:0]               cfg_polarity;
    input  wire                     cfg_binary_map;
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
    input  wire                     st_clear;
    /*verilator public_off*/

    reg                      s_rec_valid = 1'b0;
    wire                     s_rec_ready;
    reg  [REC_BITS-1:0]      s_rec_data = {REC_BITS{1'b0}};
    reg                      dw_valid = 1'b0;
    reg  [15:0]              dw_row = 16'd0;
    reg  [15:0]              dw_cblk = 16'd0;
    reg  [BC*8-1:0]          dw_codes = {BC*8{1'b0}};
    wire                     m_res_valid;
    reg                      m_res_ready = 1'b0;
    wire [RES_BITS-1:0]      m_res_data;
    wire [ROW_BINS*16-1:0]   dbg_hist_rows;
    wire [COL_BINS*16-1:0]   dbg_hist_cols;
    wire                     st_idle;
    wire [31:0]              st_epoch_end_cycles;
    wire [16:0]              st_fifo_level;
    /* verilator lint_off PINCONNECTEMPTY */
    snn_top u_core (
        .clk(clk), .rst(rst),
        .cfg_epoch_mode(cfg_epoch_mode), .cfg_epoch_us(cfg_epoch_us),
        .cfg_epoch_events(cfg_epoch_events), .cfg_polarity(cfg_polarity),
        .cfg_binary_map(cfg_binary_map), .cfg_k_yaw(cfg_k_yaw), .cfg_k_pitch(cfg_k_pitch),
        .cfg_k_fwd_h(cfg_k_fwd_h), .cfg_k_fwd_v(cfg_k_fwd_v), .cfg_jump_bins_sq(cfg_jump_bins_sq),
        .cfg_hold_count(cfg_hold_count), .cfg_gate_px_sq(cfg_gate_px_sq),
        .cfg_confirm_count(cfg_confirm_count), .cfg_cnn_score_q(cfg_cnn_score_q),
        .cfg_near_area_px(cfg_near_area_px), .cfg_cnn_period_far(cfg_cnn_period_far),
        .cfg_cnn_period_near(cfg_cnn_period_near), .cfg_fusion_hold_max(cfg_fusion_hold_max),
        .cfg_depth_lut(cfg_depth_lut),
        .cfg_boundary(), .st_clear(st_clear),
        .s_rec_valid(s_rec_valid), .s_rec_ready(s_rec_ready), .s_rec_data(s_rec_data),
        .dw_valid(dw_valid), .dw_row(dw_row), .dw_cblk(dw_cblk), .dw_codes(dw_codes),
        .m_res_valid(m_res_valid), .m_res_ready(m_res_ready), .m_res_data(m_res_data),
        .dbg_hist_rows(dbg_hist_rows), .dbg_hist_cols(dbg_hist_cols),
        .st_init_done(st_init_done), .st_idle(st_idle), .st_events_in(st_events_in),
        .st_events_dropped(st_events_dropped), .st_records_dropped(st_records_dropped),
        .st_events_invalid(), .st_cnn_overwritten(), .st_epochs(st_epochs),
        .st_epoch_end_cycles(st_epoch_end_cycles), .st_fifo_level(st_fifo_level),
        .st_block_rows(st_block_rows), .st_block_cols(st_block_cols)
    );
    /* verilator lint_on PINCONNECTEMPTY */

    // ---- files ------------------------------------------------------------------------------
    integer plan_fd, log_fd, n_epochs;
    reg [8*1024-1:0] plan_name, log_name;
    initial begin
        done = 1'b0;
        if (!$value$plusargs("REPLAY_PLAN=%s", plan_name) || !$value$plusargs("REPLAY_LOG=%s", log_name)
            || !$value$plusargs("REPLAY_EPOCHS=%d", n_epochs)) begin
            $display("snn_replay_tb: +REPLAY_PLAN, +REPLAY_LOG and +REPLAY_EPOCHS are required");
            $finish;
        end
        plan_fd = $fopen(plan_name, "r");
        log_fd = $fopen(log_name, "w");
        if (plan_fd == 0 || log_fd == 0) begin
            $display("snn_replay_tb: cannot open %0s or %0s", plan_name, log_name);
            $finish;
        end
    end

    // ---- the item at the head of the plan ----------------------------------------------------
    reg  [1:0]    cur_kind;
    reg  [PW-1:0] cur;
    reg           have = 1'b0;
    reg           loaded = 1'b0;
    integer       n_read;
    task next_item;
        begin
            n_read = $fscanf(plan_fd, "%h %h\n", cur_kind, cur);
            have = (n_read == 2);
        end
    endtask

    // ---- source, sink and logger: one step per clock, in the order of the cocotb driver --------
    integer edge_n = 0, last_accept = -10, n_results = 0;
    reg offering = 1'b0, in_beats = 1'b0, res_pending = 1'b0, finished = 1'b0;
    always @(posedge clk) begin
        if (go) begin
            if (!loaded) begin
                next_item();
                loaded = 1'b1;
            end
            edge_n = edge_n + 1;
            // sink and logger (they see the values from before this edge, like the source)
            if (res_pending) $fwrite(log_fd, "C %0d\n", st_epoch_end_cycles);
            res_pending = m_res_ready && m_res_valid;
            if (res_pending) begin
                $fwrite(log_fd, "R %0d %h %h %h\n", edge_n, m_res_data, dbg_hist_rows, dbg_hist_cols);
                n_results = n_results + 1;
            end
            m_res_ready <= 1'b1;
            if (!finished) begin
                source_step();
                if (!have && !offering && !in_beats && n_results >= n_epochs && st_idle) begin
                    $fwrite(log_fd, "D %0d\n", edge_n);
                    finished = 1'b1;
                    done <= 1'b1;
                end
            end
            if (finished) $fflush(log_fd);  // the testbench reads the log a few clocks after done
        end
    end

    task source_step;
        begin : step
            if (offering) begin
                if (!s_rec_ready) disable step;  // not taken: keep offering the same record
                offering = 1'b0;
                last_accept = edge_n;
                $fwrite(log_fd, "A %0d\n", edge_n);
                next_item();
            end
            if (in_beats) begin
                if (have && cur_kind == ITEM_BEAT) begin
                    drive_beat();
                    disable step;
                end
                dw_valid <= 1'b0;
                in_beats = 1'b0;
            end
            s_rec_valid <= 1'b0;
            if (!have) disable step;
            if (cur_kind != ITEM_REC) begin
                if (edge_n - last_accept >= 3 && st_idle) begin
                    in_beats = 1'b1;
                    drive_beat();
                end
                disable step;
            end
            // flow control: the level is the count before this edge; at most one record came since
            if ({15'd0, st_fifo_level} <= FIFO_DEPTH - 2) begin
                s_rec_valid <= 1'b1;
                s_rec_data <= cur[REC_BITS-1:0];
                offering = 1'b1;
            end
        end
    endtask

    task drive_beat;
        begin
            dw_valid <= 1'b1;
            dw_row <= cur[15:0];
            dw_cblk <= cur[31:16];
            dw_codes <= cur[32 +: BC*8];
            next_item();
        end
    endtask
endmodule
`default_nettype wire
