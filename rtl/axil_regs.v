// axil_regs: the AXI4-Lite slave of the register map of docs/registers.md (pymodel/regmap.py; the
// offsets, widths and reset values come from the generated snn_regs.vh, so none is written here).
//
// AXI4-Lite, 32-bit data, byte strobes, one outstanding transaction per direction: a write is done
// when both its address and its data have arrived (in any order), a read one clock after its
// address. OKAY, or SLVERR (and nothing changes) for an unmapped offset, a write to a read-only
// register, a refused value (EPOCH_US / EPOCH_EVENTS = 0, a CNN period that is not a power of two
// <= 65536) or a write to a run-time register while an APPLY is pending. Bits above a register's
// width read 0 and are ignored. AxPROT is ignored.
//
// Run-time registers are double-buffered: writes go to the shadow set sh_*, read back at once; the
// active set cfg_* (registers, so the AXI bus has no combinational path into the core) is loaded
// from the shadow set at the core's epoch boundary after a CTRL.APPLY (cfg_boundary from snn_top),
// or during a CTRL.SOFT_RESET (the core is held in reset for SOFT_RESET_CYCLES clocks while the set
// is loaded on each of them). rst (synchronous, active high) puts both sets at their reset values,
// the build's configuration. CTRL.CLEAR_COUNTERS pulses st_clear. Status inputs are read directly
// (one clock domain).
`default_nettype none
module axil_regs (
    clk, rst,
    s_axil_awaddr, s_axil_awprot, s_axil_awvalid, s_axil_awready,
    s_axil_wdata, s_axil_wstrb, s_axil_wvalid, s_axil_wready,
    s_axil_bresp, s_axil_bvalid, s_axil_bready,
    s_axil_araddr, s_axil_arprot, s_axil_arvalid, s_axil_arready,
    s_axil_rdata, s_axil_rresp, s_axil_rvalid, s_axil_rready,
    core_rst, st_clear, cfg_boundary,
    st_init_done, st_idle, st_events_in, st_events_dropped, st_records_dropped, st_events_invalid,
    st_cnn_overwritten, st_epochs, st_epoch_end_cycles, st_fifo_level,
    cfg_epoch_mode, cfg_epoch_us, cfg_epoch_events, cfg_polarity, cfg_binary_map, cfg_k_yaw,
    cfg_k_pitch, cfg_k_fwd_h, cfg_k_fwd_v, cfg_jump_bins_sq, cfg_hold_count, cfg_gate_px_sq,
    cfg_confirm_count, cfg_cnn_score_q, cfg_near_area_px, cfg_cnn_period_far, cfg_cnn_period_near,
    cfg_fusion_hold_max, cfg_depth_lut
);
`include "snn_config.vh"
`include "snn_regs.vh"
    localparam integer AB = REG_ADDR_BITS;
    localparam integer NQ = DEPTH_LUT_N;
    localparam integer LB = DEPTH_LUT_BITS;
    localparam [AB-3:0] LUT_W0 = REG_DEPTH_LUT_BASE[AB-1:2];  // word address of DEPTH_LUT[0]
    localparam [1:0] OKAY = 2'b00, SLVERR = 2'b10;
    input  wire          clk;
    input  wire          rst;
    input  wire [AB-1:0] s_axil_awaddr;
    input  wire [2:0]    s_axil_awprot;
    input  wire          s_axil_awvalid;
    output wire          s_axil_awready;
    input  wire [31:0]   s_axil_wdata;
    input  wire [3:0]    s_axil_wstrb;
    input  wire          s_axil_wvalid;
    output wire          s_axil_wready;
    output reg  [1:0]    s_axil_bresp;
    output reg           s_axil_bvalid;
    input  wire          s_axil_bready;
    input  wire [AB-1:0] s_axil_araddr;
    input  wire [2:0]    s_axil_arprot;
    input  wire          s_axil_arvalid;
    output wire          s_axil_arready;
    output reg  [31:0]   s_axil_rdata;
    output reg  [1:0]    s_axil_rresp;
    output reg           s_axil_rvalid;
    input  wire          s_axil_rready;
    output reg           core_rst;      // reset of snn_top: rst or a soft reset
    output reg           st_clear;      // one-clock pulse: zero the status counters
    input  wire          cfg_boundary;  // snn_top's epoch boundary
    input  wire          st_init_done;
    input  wire          st_idle;
    input  wire [31:0]   st_events_in;
    input  wire [31:0]   st_events_dropped;
    input  wire [31:0]   st_records_dropped;
    input  wire [31:0]   st_events_invalid;
    input  wire [31:0]   st_cnn_overwritten;
    input  wire [31:0]   st_epochs;
    input  wire [31:0]   st_epoch_end_cycles;
    input  wire [16:0]   st_fifo_level;
    output reg [REG_EPOCH_MODE_W-1:0] cfg_epoch_mode;
    output reg [REG_EPOCH_US_W-1:0] cfg_epoch_us;
    output reg [REG_EPOCH_EVENTS_W-1:0] cfg_epoch_events;
    output reg [REG_POLARITY_W-1:0] cfg_polarity;
    output reg [REG_BINARY_MAP_W-1:0] cfg_binary_map;
    output reg [REG_K_YAW_W-1:0] cfg_k_yaw;
    output reg [REG_K_PITCH_W-1:0] cfg_k_pitch;
    output reg [REG_K_FWD_H_W-1:0] cfg_k_fwd_h;
    output reg [REG_K_FWD_V_W-1:0] cfg_k_fwd_v;
    output reg [REG_JUMP_BINS_SQ_W-1:0] cfg_jump_bins_sq;
    output reg [REG_HOLD_COUNT_W-1:0] cfg_hold_count;
    output reg [REG_GATE_PX_SQ_W-1:0] cfg_gate_px_sq;
    output reg [REG_CONFIRM_COUNT_W-1:0] cfg_confirm_count;
    output reg [REG_CNN_SCORE_Q_W-1:0] cfg_cnn_score_q;
    output reg [REG_NEAR_AREA_PX_W-1:0] cfg_near_area_px;
    output reg [REG_CNN_PERIOD_FAR_W-1:0] cfg_cnn_period_far;
    output reg [REG_CNN_PERIOD_NEAR_W-1:0] cfg_cnn_period_near;
    output reg [REG_FUSION_HOLD_MAX_W-1:0] cfg_fusion_hold_max;
    output reg  [NQ*LB-1:0] cfg_depth_lut;

    // ---- shadow set ------------------------------------------------------------------------
    reg  [REG_EPOCH_MODE_W-1:0] sh_epoch_mode;
    reg  [REG_EPOCH_US_W-1:0] sh_epoch_us;
    reg  [REG_EPOCH_EVENTS_W-1:0] sh_epoch_events;
    reg  [REG_POLARITY_W-1:0] sh_polarity;
    reg  [REG_BINARY_MAP_W-1:0] sh_binary_map;
    reg  [REG_K_YAW_W-1:0] sh_k_yaw;
    reg  [REG_K_PITCH_W-1:0] sh_k_pitch;
    reg  [REG_K_FWD_H_W-1:0] sh_k_fwd_h;
    reg  [REG_K_FWD_V_W-1:0] sh_k_fwd_v;
    reg  [REG_JUMP_BINS_SQ_W-1:0] sh_jump_bins_sq;
    reg  [REG_HOLD_COUNT_W-1:0] sh_hold_count;
    reg  [REG_GATE_PX_SQ_W-1:0] sh_gate_px_sq;
    reg  [REG_CONFIRM_COUNT_W-1:0] sh_confirm_count;
    reg  [REG_CNN_SCORE_Q_W-1:0] sh_cnn_score_q;
    reg  [REG_NEAR_AREA_PX_W-1:0] sh_near_area_px;
    reg  [REG_CNN_PERIOD_FAR_W-1:0] sh_cnn_period_far;
    reg  [REG_CNN_PERIOD_NEAR_W-1:0] sh_cnn_period_near;
    reg  [REG_FUSION_HOLD_MAX_W-1:0] sh_fusion_hold_max;
    reg  [LB-1:0] sh_lut [0:NQ-1];
    reg           apply_pending;
    reg  [3:0]    soft_cnt;  // clocks of soft reset left
    wire          soft_busy = soft_cnt != 4'd0;

    // The read value of every register, by register index (the DEPTH_LUT entries last). The address
    // decode below is a pure function of the address: a function reading module variables would not
    // be re-evaluated when they change (Verilog sensitivity), so the values live in this array.
    localparam integer NFIX = 42;
    localparam integer NR = NFIX + NQ;
    wire [31:0] rd_word [0:NR-1];
    assign rd_word[0] = {REG_ID_RESET};
    assign rd_word[1] = {REG_VERSION_RESET};
    assign rd_word[2] = {29'd0, apply_pending, 1'b0, soft_busy};
    assign rd_word[3] = {29'd0, apply_pending, st_idle, st_init_done};
    assign rd_word[4] = {REG_BUILD_FLAGS_RESET};
    assign rd_word[5] = {REG_WIDTH_RESET};
    assign rd_word[6] = {REG_HEIGHT_RESET};
    assign rd_word[7] = {REG_SPAN_RESET};
    assign rd_word[8] = {REG_POOL_RESET};
    assign rd_word[9] = {REG_COUNTER_BITS_RESET};
    assign rd_word[10] = {REG_ROW_BINS_RESET};
    assign rd_word[11] = {REG_COL_BINS_RESET};
    assign rd_word[12] = {REG_BLOCK_ROWS_RESET};
    assign rd_word[13] = {REG_BLOCK_COLS_RESET};
    assign rd_word[14] = {REG_FIFO_DEPTH_RESET};
    assign rd_word[15] = {REG_DEPTH_BITS_RESET};
    assign rd_word[16] = {31'd0, sh_epoch_mode};
    assign rd_word[17] = {8'd0, sh_epoch_us};
    assign rd_word[18] = {8'd0, sh_epoch_events};
    assign rd_word[19] = {30'd0, sh_polarity};
    assign rd_word[20] = {31'd0, sh_binary_map};
    assign rd_word[21] = {9'd0, sh_k_yaw};
    assign rd_word[22] = {9'd0, sh_k_pitch};
    assign rd_word[23] = {9'd0, sh_k_fwd_h};
    assign rd_word[24] = {9'd0, sh_k_fwd_v};
    assign rd_word[25] = {sh_jump_bins_sq};
    assign rd_word[26] = {30'd0, sh_hold_count};
    assign rd_word[27] = {sh_gate_px_sq};
    assign rd_word[28] = {24'd0, sh_confirm_count};
    assign rd_word[29] = {15'd0, sh_cnn_score_q};
    assign rd_word[30] = {sh_near_area_px};
    assign rd_word[31] = {15'd0, sh_cnn_period_far};
    assign rd_word[32] = {15'd0, sh_cnn_period_near};
    assign rd_word[33] = {16'd0, sh_fusion_hold_max};
    assign rd_word[34] = {st_events_in};
    assign rd_word[35] = {st_events_dropped};
    assign rd_word[36] = {st_records_dropped};
    assign rd_word[37] = {st_events_invalid};
    assign rd_word[38] = {st_cnn_overwritten};
    assign rd_word[39] = {st_epochs};
    assign rd_word[40] = {st_epoch_end_cycles};
    assign rd_word[41] = {15'd0, st_fifo_level};
    genvar gq;
    generate
        for (gq = 0; gq < NQ; gq = gq + 1) begin : g_lut_rd
            assign rd_word[NFIX + gq] = {{(32 - LB){1'b0}}, sh_lut[gq]};
        end
    endgenerate

    localparam integer RIB = $clog2(NR);  // index bits
    // Waived (UNUSEDSIGNAL): i < NR, so only its low RIB bits are an index.
    /* verilator lint_off UNUSEDSIGNAL */
    function automatic [RIB:0] hit_at(input integer i);
        hit_at = {1'b1, i[RIB-1:0]};
    endfunction
    /* verilator lint_on UNUSEDSIGNAL */
    // {hit, index} of the register at word address wa
    function automatic [RIB:0] reg_index(input [AB-3:0] wa);
        integer q;
        begin
            reg_index = {(RIB + 1){1'b0}};
            case (wa)
            REG_ID[AB-1:2]: reg_index = hit_at(0);
            REG_VERSION[AB-1:2]: reg_index = hit_at(1);
            REG_CTRL[AB-1:2]: reg_index = hit_at(2);
            REG_STATUS[AB-1:2]: reg_index = hit_at(3);
            REG_BUILD_FLAGS[AB-1:2]: reg_index = hit_at(4);
            REG_WIDTH[AB-1:2]: reg_index = hit_at(5);
            REG_HEIGHT[AB-1:2]: reg_index = hit_at(6);
            REG_SPAN[AB-1:2]: reg_index = hit_at(7);
            REG_POOL[AB-1:2]: reg_index = hit_at(8);
            REG_COUNTER_BITS[AB-1:2]: reg_index = hit_at(9);
            REG_ROW_BINS[AB-1:2]: reg_index = hit_at(10);
            REG_COL_BINS[AB-1:2]: reg_index = hit_at(11);
            REG_BLOCK_ROWS[AB-1:2]: reg_index = hit_at(12);
            REG_BLOCK_COLS[AB-1:2]: reg_index = hit_at(13);
            REG_FIFO_DEPTH[AB-1:2]: reg_index = hit_at(14);
            REG_DEPTH_BITS[AB-1:2]: reg_index = hit_at(15);
            REG_EPOCH_MODE[AB-1:2]: reg_index = hit_at(16);
            REG_EPOCH_US[AB-1:2]: reg_index = hit_at(17);
            REG_EPOCH_EVENTS[AB-1:2]: reg_index = hit_at(18);
            REG_POLARITY[AB-1:2]: reg_index = hit_at(19);
            REG_BINARY_MAP[AB-1:2]: reg_index = hit_at(20);
            REG_K_YAW[AB-1:2]: reg_index = hit_at(21);
            REG_K_PITCH[AB-1:2]: reg_index = hit_at(22);
            REG_K_FWD_H[AB-1:2]: reg_index = hit_at(23);
            REG_K_FWD_V[AB-1:2]: reg_index = hit_at(24);
            REG_JUMP_BINS_SQ[AB-1:2]: reg_index = hit_at(25);
            REG_HOLD_COUNT[AB-1:2]: reg_index = hit_at(26);
            REG_GATE_PX_SQ[AB-1:2]: reg_index = hit_at(27);
            REG_CONFIRM_COUNT[AB-1:2]: reg_index = hit_at(28);
            REG_CNN_SCORE_Q[AB-1:2]: reg_index = hit_at(29);
            REG_NEAR_AREA_PX[AB-1:2]: reg_index = hit_at(30);
            REG_CNN_PERIOD_FAR[AB-1:2]: reg_index = hit_at(31);
            REG_CNN_PERIOD_NEAR[AB-1:2]: reg_index = hit_at(32);
            REG_FUSION_HOLD_MAX[AB-1:2]: reg_index = hit_at(33);
            REG_EVENTS_IN[AB-1:2]: reg_index = hit_at(34);
            REG_EVENTS_DROPPED[AB-1:2]: reg_index = hit_at(35);
            REG_RECORDS_DROPPED[AB-1:2]: reg_index = hit_at(36);
            REG_EVENTS_INVALID[AB-1:2]: reg_index = hit_at(37);
            REG_CNN_OVERWRITTEN[AB-1:2]: reg_index = hit_at(38);
            REG_EPOCHS[AB-1:2]: reg_index = hit_at(39);
            REG_EPOCH_END_CYCLES[AB-1:2]: reg_index = hit_at(40);
            REG_FIFO_LEVEL[AB-1:2]: reg_index = hit_at(41);
            default:
                for (q = 0; q < NQ; q = q + 1)
                    if (wa == LUT_W0 + q[AB-3:0]) reg_index = hit_at(NFIX + q);
            endcase
        end
    endfunction

    // the run-time registers that accept writes (SLVERR for every other mapped register)
    function automatic reg_rw(input [AB-3:0] wa);
        begin
            reg_rw = 1'b0;
            case (wa)
            REG_EPOCH_MODE[AB-1:2]: reg_rw = REG_EPOCH_MODE_RW != 0;
            REG_EPOCH_US[AB-1:2]: reg_rw = REG_EPOCH_US_RW != 0;
            REG_EPOCH_EVENTS[AB-1:2]: reg_rw = REG_EPOCH_EVENTS_RW != 0;
            REG_POLARITY[AB-1:2]: reg_rw = REG_POLARITY_RW != 0;
            REG_BINARY_MAP[AB-1:2]: reg_rw = REG_BINARY_MAP_RW != 0;
            REG_K_YAW[AB-1:2]: reg_rw = REG_K_YAW_RW != 0;
            REG_K_PITCH[AB-1:2]: reg_rw = REG_K_PITCH_RW != 0;
            REG_K_FWD_H[AB-1:2]: reg_rw = REG_K_FWD_H_RW != 0;
            REG_K_FWD_V[AB-1:2]: reg_rw = REG_K_FWD_V_RW != 0;
            REG_JUMP_BINS_SQ[AB-1:2]: reg_rw = REG_JUMP_BINS_SQ_RW != 0;
            REG_HOLD_COUNT[AB-1:2]: reg_rw = REG_HOLD_COUNT_RW != 0;
            REG_GATE_PX_SQ[AB-1:2]: reg_rw = REG_GATE_PX_SQ_RW != 0;
            REG_CONFIRM_COUNT[AB-1:2]: reg_rw = REG_CONFIRM_COUNT_RW != 0;
            REG_CNN_SCORE_Q[AB-1:2]: reg_rw = REG_CNN_SCORE_Q_RW != 0;
            REG_NEAR_AREA_PX[AB-1:2]: reg_rw = REG_NEAR_AREA_PX_RW != 0;
            REG_CNN_PERIOD_FAR[AB-1:2]: reg_rw = REG_CNN_PERIOD_FAR_RW != 0;
            REG_CNN_PERIOD_NEAR[AB-1:2]: reg_rw = REG_CNN_PERIOD_NEAR_RW != 0;
            REG_FUSION_HOLD_MAX[AB-1:2]: reg_rw = REG_FUSION_HOLD_MAX_RW != 0;
            default: reg_rw = (wa >= LUT_W0) && ({{(34 - AB){1'b0}}, wa - LUT_W0} < NQ);
            endcase
        end
    endfunction

    // ---- write channel ---------------------------------------------------------------------
    reg          aw_full, w_full;
    reg [AB-1:0] aw_addr;
    reg [31:0]   w_data;
    reg [3:0]    w_strb;
    assign s_axil_awready = !aw_full;
    assign s_axil_wready = !w_full;
    wire do_write = aw_full && w_full && !s_axil_bvalid;
    wire [RIB:0] w_idx = reg_index(aw_addr[AB-1:2]);
    wire [32:0]  w_cur = w_idx[RIB] ? {1'b1, rd_word[w_idx[RIB-1:0]]} : 33'd0;
    wire         w_hit = w_cur[32];
    wire [31:0]  w_mask = {{8{w_strb[3]}}, {8{w_strb[2]}}, {8{w_strb[1]}}, {8{w_strb[0]}}};
    wire [31:0]  wv = (w_cur[31:0] & ~w_mask) | (w_data & w_mask);  // the merged new value
    wire         w_ctrl = aw_addr[AB-1:2] == REG_CTRL[AB-1:2];
    wire [31:0]  wv_m1 = wv - 32'd1;
    wire         pow2_ok = (wv != 32'd0) && ((wv & wv_m1) == 32'd0) && (wv <= 32'd65536);
    reg          w_value_ok;
    always @* begin
        case (aw_addr[AB-1:2])
            REG_EPOCH_US[AB-1:2], REG_EPOCH_EVENTS[AB-1:2]: w_value_ok = wv[23:0] != 24'd0;
            REG_CNN_PERIOD_FAR[AB-1:2], REG_CNN_PERIOD_NEAR[AB-1:2]: w_value_ok = pow2_ok;
            default: w_value_ok = 1'b1;
        endcase
    end
    wire w_cfg_ok = w_hit && reg_rw(aw_addr[AB-1:2]) && w_value_ok && !apply_pending;
    wire w_ok = w_ctrl || w_cfg_ok;
    wire ctrl_soft = do_write && w_ctrl && w_strb[0] && w_data[0];
    wire ctrl_clear = do_write && w_ctrl && w_strb[0] && w_data[1];
    wire ctrl_apply = do_write && w_ctrl && w_strb[0] && w_data[2];
    wire load = soft_busy || (apply_pending && cfg_boundary);

    integer q;
    always @(posedge clk) begin
        st_clear <= ctrl_clear;
        core_rst <= rst || ctrl_soft || soft_busy;
        if (rst) begin
            aw_full <= 1'b0;
            w_full <= 1'b0;
            s_axil_bvalid <= 1'b0;
            s_axil_bresp <= OKAY;
            apply_pending <= 1'b0;
            soft_cnt <= 4'd0;
            st_clear <= 1'b0;
            sh_epoch_mode <= REG_EPOCH_MODE_RESET;
            sh_epoch_us <= REG_EPOCH_US_RESET;
            sh_epoch_events <= REG_EPOCH_EVENTS_RESET;
            sh_polarity <= REG_POLARITY_RESET;
            sh_binary_map <= REG_BINARY_MAP_RESET;
            sh_k_yaw <= REG_K_YAW_RESET;
            sh_k_pitch <= REG_K_PITCH_RESET;
            sh_k_fwd_h <= REG_K_FWD_H_RESET;
            sh_k_fwd_v <= REG_K_FWD_V_RESET;
            sh_jump_bins_sq <= REG_JUMP_BINS_SQ_RESET;
            sh_hold_count <= REG_HOLD_COUNT_RESET;
            sh_gate_px_sq <= REG_GATE_PX_SQ_RESET;
            sh_confirm_count <= REG_CONFIRM_COUNT_RESET;
            sh_cnn_score_q <= REG_CNN_SCORE_Q_RESET;
            sh_near_area_px <= REG_NEAR_AREA_PX_RESET;
            sh_cnn_period_far <= REG_CNN_PERIOD_FAR_RESET;
            sh_cnn_period_near <= REG_CNN_PERIOD_NEAR_RESET;
            sh_fusion_hold_max <= REG_FUSION_HOLD_MAX_RESET;
            cfg_epoch_mode <= REG_EPOCH_MODE_RESET;
            cfg_epoch_us <= REG_EPOCH_US_RESET;
            cfg_epoch_events <= REG_EPOCH_EVENTS_RESET;
            cfg_polarity <= REG_POLARITY_RESET;
            cfg_binary_map <= REG_BINARY_MAP_RESET;
            cfg_k_yaw <= REG_K_YAW_RESET;
            cfg_k_pitch <= REG_K_PITCH_RESET;
            cfg_k_fwd_h <= REG_K_FWD_H_RESET;
            cfg_k_fwd_v <= REG_K_FWD_V_RESET;
            cfg_jump_bins_sq <= REG_JUMP_BINS_SQ_RESET;
            cfg_hold_count <= REG_HOLD_COUNT_RESET;
            cfg_gate_px_sq <= REG_GATE_PX_SQ_RESET;
            cfg_confirm_count <= REG_CONFIRM_COUNT_RESET;
            cfg_cnn_score_q <= REG_CNN_SCORE_Q_RESET;
            cfg_near_area_px <= REG_NEAR_AREA_PX_RESET;
            cfg_cnn_period_far <= REG_CNN_PERIOD_FAR_RESET;
            cfg_cnn_period_near <= REG_CNN_PERIOD_NEAR_RESET;
            cfg_fusion_hold_max <= REG_FUSION_HOLD_MAX_RESET;
            for (q = 0; q < NQ; q = q + 1) begin
                sh_lut[q] <= DEPTH_LUT_FLAT[q*LB +: LB];
                cfg_depth_lut[q*LB +: LB] <= DEPTH_LUT_FLAT[q*LB +: LB];
            end
        end else begin
            if (s_axil_awvalid && !aw_full) begin
                aw_full <= 1'b1;
                aw_addr <= s_axil_awaddr;
            end
            if (s_axil_wvalid && !w_full) begin
                w_full <= 1'b1;
                w_data <= s_axil_wdata;
                w_strb <= s_axil_wstrb;
            end
            if (s_axil_bvalid && s_axil_bready) s_axil_bvalid <= 1'b0;
            if (do_write) begin
                aw_full <= 1'b0;
                w_full <= 1'b0;
                s_axil_bvalid <= 1'b1;
                s_axil_bresp <= w_ok ? OKAY : SLVERR;
            end
            if (do_write && w_cfg_ok) begin
                case (aw_addr[AB-1:2])
                REG_EPOCH_MODE[AB-1:2]: sh_epoch_mode <= wv[REG_EPOCH_MODE_W-1:0];
                REG_EPOCH_US[AB-1:2]: sh_epoch_us <= wv[REG_EPOCH_US_W-1:0];
                REG_EPOCH_EVENTS[AB-1:2]: sh_epoch_events <= wv[REG_EPOCH_EVENTS_W-1:0];
                REG_POLARITY[AB-1:2]: sh_polarity <= wv[REG_POLARITY_W-1:0];
                REG_BINARY_MAP[AB-1:2]: sh_binary_map <= wv[REG_BINARY_MAP_W-1:0];
                REG_K_YAW[AB-1:2]: sh_k_yaw <= wv[REG_K_YAW_W-1:0];
                REG_K_PITCH[AB-1:2]: sh_k_pitch <= wv[REG_K_PITCH_W-1:0];
                REG_K_FWD_H[AB-1:2]: sh_k_fwd_h <= wv[REG_K_FWD_H_W-1:0];
                REG_K_FWD_V[AB-1:2]: sh_k_fwd_v <= wv[REG_K_FWD_V_W-1:0];
                REG_JUMP_BINS_SQ[AB-1:2]: sh_jump_bins_sq <= wv[REG_JUMP_BINS_SQ_W-1:0];
                REG_HOLD_COUNT[AB-1:2]: sh_hold_count <= wv[REG_HOLD_COUNT_W-1:0];
                REG_GATE_PX_SQ[AB-1:2]: sh_gate_px_sq <= wv[REG_GATE_PX_SQ_W-1:0];
                REG_CONFIRM_COUNT[AB-1:2]: sh_confirm_count <= wv[REG_CONFIRM_COUNT_W-1:0];
                REG_CNN_SCORE_Q[AB-1:2]: sh_cnn_score_q <= wv[REG_CNN_SCORE_Q_W-1:0];
                REG_NEAR_AREA_PX[AB-1:2]: sh_near_area_px <= wv[REG_NEAR_AREA_PX_W-1:0];
                REG_CNN_PERIOD_FAR[AB-1:2]: sh_cnn_period_far <= wv[REG_CNN_PERIOD_FAR_W-1:0];
                REG_CNN_PERIOD_NEAR[AB-1:2]: sh_cnn_period_near <= wv[REG_CNN_PERIOD_NEAR_W-1:0];
                REG_FUSION_HOLD_MAX[AB-1:2]: sh_fusion_hold_max <= wv[REG_FUSION_HOLD_MAX_W-1:0];
                default:
                    for (q = 0; q < NQ; q = q + 1)
                        if (aw_addr[AB-1:2] == LUT_W0 + q[AB-3:0]) sh_lut[q] <= wv[LB-1:0];
                endcase
            end
            // the active set
            if (load) begin
                cfg_epoch_mode <= sh_epoch_mode;
                cfg_epoch_us <= sh_epoch_us;
                cfg_epoch_events <= sh_epoch_events;
                cfg_polarity <= sh_polarity;
                cfg_binary_map <= sh_binary_map;
                cfg_k_yaw <= sh_k_yaw;
                cfg_k_pitch <= sh_k_pitch;
                cfg_k_fwd_h <= sh_k_fwd_h;
                cfg_k_fwd_v <= sh_k_fwd_v;
                cfg_jump_bins_sq <= sh_jump_bins_sq;
                cfg_hold_count <= sh_hold_count;
                cfg_gate_px_sq <= sh_gate_px_sq;
                cfg_confirm_count <= sh_confirm_count;
                cfg_cnn_score_q <= sh_cnn_score_q;
                cfg_near_area_px <= sh_near_area_px;
                cfg_cnn_period_far <= sh_cnn_period_far;
                cfg_cnn_period_near <= sh_cnn_period_near;
                cfg_fusion_hold_max <= sh_fusion_hold_max;
                for (q = 0; q < NQ; q = q + 1) cfg_depth_lut[q*LB +: LB] <= sh_lut[q];
            end
            if (soft_busy) soft_cnt <= soft_cnt - 4'd1;
            if (ctrl_soft) soft_cnt <= SOFT_RESET_CYCLES[3:0];
            if (load || ctrl_soft) apply_pending <= 1'b0;
            else if (ctrl_apply) apply_pending <= 1'b1;
        end
    end

    // ---- read channel ----------------------------------------------------------------------
    wire [RIB:0] r_idx = reg_index(s_axil_araddr[AB-1:2]);
    wire [32:0] r_val = r_idx[RIB] ? {1'b1, rd_word[r_idx[RIB-1:0]]} : 33'd0;
    assign s_axil_arready = !s_axil_rvalid;
    always @(posedge clk) begin
        if (rst) begin
            s_axil_rvalid <= 1'b0;
            s_axil_rdata <= 32'd0;
            s_axil_rresp <= OKAY;
        end else begin
            if (s_axil_rvalid && s_axil_rready) s_axil_rvalid <= 1'b0;
            if (s_axil_arvalid && !s_axil_rvalid) begin
                s_axil_rvalid <= 1'b1;
                s_axil_rdata <= r_val[31:0];
                s_axil_rresp <= r_val[32] ? OKAY : SLVERR;
            end
        end
    end

    wire unused_ok = &{1'b0, s_axil_awprot, s_axil_arprot, aw_addr[1:0], s_axil_araddr[1:0]};
endmodule
`default_nettype wire
