// snn_axil_top: the top users deploy on a Zynq: snn_top (the event pipeline) configured through the
// AXI4-Lite register block axil_regs (docs/registers.md). The record input, the depth write port,
// the result stream and the histogram debug buses are snn_top's (docs/rtl.md); the status counters
// are read through registers, with st_init_done, st_idle and st_fifo_level also on pins for a host
// or DMA that needs them every clock (flow control, depth-map writes). One clock, synchronous
// active-high reset (e.g. proc_sys_reset's peripheral_reset); rst also resets the registers to
// the build's configuration.
`default_nettype none
module snn_axil_top (
    clk, rst,
    s_axil_awaddr, s_axil_awprot, s_axil_awvalid, s_axil_awready,
    s_axil_wdata, s_axil_wstrb, s_axil_wvalid, s_axil_wready,
    s_axil_bresp, s_axil_bvalid, s_axil_bready,
    s_axil_araddr, s_axil_arprot, s_axil_arvalid, s_axil_arready,
    s_axil_rdata, s_axil_rresp, s_axil_rvalid, s_axil_rready,
    s_rec_valid, s_rec_ready, s_rec_data,
    dw_valid, dw_row, dw_cblk, dw_codes,
    m_res_valid, m_res_ready, m_res_data,
    dbg_hist_rows, dbg_hist_cols,
    st_init_done, st_idle, st_fifo_level
);
`include "snn_config.vh"
`include "snn_geometry.vh"
`include "snn_regs.vh"
    localparam integer AB = REG_ADDR_BITS;
    localparam integer REC_BITS = 3 + T_BITS + 4 * LANE_BITS;
    localparam integer RES_BITS = 440;  // EPOCH_DTYPE.itemsize * 8
    localparam integer NQ = DEPTH_LUT_N;
    input  wire                   clk;
    input  wire                   rst;
    input  wire [AB-1:0]          s_axil_awaddr;
    input  wire [2:0]             s_axil_awprot;
    input  wire                   s_axil_awvalid;
    output wire                   s_axil_awready;
    input  wire [31:0]            s_axil_wdata;
    input  wire [3:0]             s_axil_wstrb;
    input  wire                   s_axil_wvalid;
    output wire                   s_axil_wready;
    output wire [1:0]             s_axil_bresp;
    output wire                   s_axil_bvalid;
    input  wire                   s_axil_bready;
    input  wire [AB-1:0]          s_axil_araddr;
    input  wire [2:0]             s_axil_arprot;
    input  wire                   s_axil_arvalid;
    output wire                   s_axil_arready;
    output wire [31:0]            s_axil_rdata;
    output wire [1:0]             s_axil_rresp;
    output wire                   s_axil_rvalid;
    input  wire                   s_axil_rready;
    input  wire                   s_rec_valid;
    output wire                   s_rec_ready;
    input  wire [REC_BITS-1:0]    s_rec_data;
    input  wire                   dw_valid;
    input  wire [15:0]            dw_row;
    input  wire [15:0]            dw_cblk;
    input  wire [BC*8-1:0]        dw_codes;
    output wire                   m_res_valid;
    input  wire                   m_res_ready;
    output wire [RES_BITS-1:0]    m_res_data;
    output wire [ROW_BINS*16-1:0] dbg_hist_rows;
    output wire [COL_BINS*16-1:0] dbg_hist_cols;
    output wire                   st_init_done;
    output wire                   st_idle;
    output wire [16:0]            st_fifo_level;

    wire [REG_EPOCH_MODE_W-1:0] cfg_epoch_mode;
    wire [REG_EPOCH_US_W-1:0] cfg_epoch_us;
    wire [REG_EPOCH_EVENTS_W-1:0] cfg_epoch_events;
    wire [REG_POLARITY_W-1:0] cfg_polarity;
    wire [REG_BINARY_MAP_W-1:0] cfg_binary_map;
    wire [REG_K_YAW_W-1:0] cfg_k_yaw;
    wire [REG_K_PITCH_W-1:0] cfg_k_pitch;
    wire [REG_K_FWD_H_W-1:0] cfg_k_fwd_h;
    wire [REG_K_FWD_V_W-1:0] cfg_k_fwd_v;
    wire [REG_JUMP_BINS_SQ_W-1:0] cfg_jump_bins_sq;
    wire [REG_HOLD_COUNT_W-1:0] cfg_hold_count;
    wire [REG_GATE_PX_SQ_W-1:0] cfg_gate_px_sq;
    wire [REG_CONFIRM_COUNT_W-1:0] cfg_confirm_count;
    wire [REG_CNN_SCORE_Q_W-1:0] cfg_cnn_score_q;
    wire [REG_NEAR_AREA_PX_W-1:0] cfg_near_area_px;
    wire [REG_CNN_PERIOD_FAR_W-1:0] cfg_cnn_period_far;
    wire [REG_CNN_PERIOD_NEAR_W-1:0] cfg_cnn_period_near;
    wire [REG_FUSION_HOLD_MAX_W-1:0] cfg_fusion_hold_max;
    wire [NQ*DEPTH_LUT_BITS-1:0] cfg_depth_lut;
    wire        core_rst, st_clear, cfg_boundary;
    wire [31:0] st_events_in, st_events_dropped, st_records_dropped, st_events_invalid;
    wire [31:0] st_cnn_overwritten, st_epochs, st_epoch_end_cycles;
    // Waived (UNUSEDSIGNAL): BR and BC are registers (BLOCK_ROWS / BLOCK_COLS) from the map.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [15:0] st_block_rows, st_block_cols;
    /* verilator lint_on UNUSEDSIGNAL */

    axil_regs u_regs (
        .clk(clk), .rst(rst),
        .s_axil_awaddr(s_axil_awaddr), .s_axil_awprot(s_axil_awprot), .s_axil_awvalid(s_axil_awvalid),
        .s_axil_awready(s_axil_awready), .s_axil_wdata(s_axil_wdata), .s_axil_wstrb(s_axil_wstrb),
        .s_axil_wvalid(s_axil_wvalid), .s_axil_wready(s_axil_wready), .s_axil_bresp(s_axil_bresp),
        .s_axil_bvalid(s_axil_bvalid), .s_axil_bready(s_axil_bready), .s_axil_araddr(s_axil_araddr),
        .s_axil_arprot(s_axil_arprot), .s_axil_arvalid(s_axil_arvalid), .s_axil_arready(s_axil_arready),
        .s_axil_rdata(s_axil_rdata), .s_axil_rresp(s_axil_rresp), .s_axil_rvalid(s_axil_rvalid),
        .s_axil_rready(s_axil_rready),
        .core_rst(core_rst), .st_clear(st_clear), .cfg_boundary(cfg_boundary),
        .st_init_done(st_init_done), .st_idle(st_idle), .st_events_in(st_events_in),
        .st_events_dropped(st_events_dropped), .st_records_dropped(st_records_dropped),
        .st_events_invalid(st_events_invalid), .st_cnn_overwritten(st_cnn_overwritten), .st_epochs(st_epochs),
        .st_epoch_end_cycles(st_epoch_end_cycles), .st_fifo_level(st_fifo_level),
        .cfg_epoch_mode(cfg_epoch_mode), .cfg_epoch_us(cfg_epoch_us),
        .cfg_epoch_events(cfg_epoch_events), .cfg_polarity(cfg_polarity),
        .cfg_binary_map(cfg_binary_map), .cfg_k_yaw(cfg_k_yaw), .cfg_k_pitch(cfg_k_pitch),
        .cfg_k_fwd_h(cfg_k_fwd_h), .cfg_k_fwd_v(cfg_k_fwd_v), .cfg_jump_bins_sq(cfg_jump_bins_sq),
        .cfg_hold_count(cfg_hold_count), .cfg_gate_px_sq(cfg_gate_px_sq),
        .cfg_confirm_count(cfg_confirm_count), .cfg_cnn_score_q(cfg_cnn_score_q),
        .cfg_near_area_px(cfg_near_area_px), .cfg_cnn_period_far(cfg_cnn_period_far),
        .cfg_cnn_period_near(cfg_cnn_period_near), .cfg_fusion_hold_max(cfg_fusion_hold_max),
        .cfg_depth_lut(cfg_depth_lut)
    );

    snn_top u_core (
        .clk(clk), .rst(core_rst),
        .cfg_epoch_mode(cfg_epoch_mode), .cfg_epoch_us(cfg_epoch_us),
        .cfg_epoch_events(cfg_epoch_events), .cfg_polarity(cfg_polarity),
        .cfg_binary_map(cfg_binary_map), .cfg_k_yaw(cfg_k_yaw), .cfg_k_pitch(cfg_k_pitch),
        .cfg_k_fwd_h(cfg_k_fwd_h), .cfg_k_fwd_v(cfg_k_fwd_v), .cfg_jump_bins_sq(cfg_jump_bins_sq),
        .cfg_hold_count(cfg_hold_count), .cfg_gate_px_sq(cfg_gate_px_sq),
        .cfg_confirm_count(cfg_confirm_count), .cfg_cnn_score_q(cfg_cnn_score_q),
        .cfg_near_area_px(cfg_near_area_px), .cfg_cnn_period_far(cfg_cnn_period_far),
        .cfg_cnn_period_near(cfg_cnn_period_near), .cfg_fusion_hold_max(cfg_fusion_hold_max),
        .cfg_depth_lut(cfg_depth_lut),
        .cfg_boundary(cfg_boundary), .st_clear(st_clear),
        .s_rec_valid(s_rec_valid), .s_rec_ready(s_rec_ready), .s_rec_data(s_rec_data),
        .dw_valid(dw_valid), .dw_row(dw_row), .dw_cblk(dw_cblk), .dw_codes(dw_codes),
        .m_res_valid(m_res_valid), .m_res_ready(m_res_ready), .m_res_data(m_res_data),
        .dbg_hist_rows(dbg_hist_rows), .dbg_hist_cols(dbg_hist_cols),
        .st_init_done(st_init_done), .st_idle(st_idle), .st_events_in(st_events_in),
        .st_events_dropped(st_events_dropped), .st_records_dropped(st_records_dropped),
        .st_events_invalid(st_events_invalid), .st_cnn_overwritten(st_cnn_overwritten), .st_epochs(st_epochs),
        .st_epoch_end_cycles(st_epoch_end_cycles), .st_fifo_level(st_fifo_level),
        .st_block_rows(st_block_rows), .st_block_cols(st_block_cols)
    );
endmodule
`default_nettype wire
