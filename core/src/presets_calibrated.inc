// Written by oss_compare.calibrate (make presets) from its preset files; do not edit.
// Setup version 2: name, d (mm), rho_d, the file with the fit's record.
const Calibration kCalibrated[] = {
    {"apple", 6.449435412646282, 0.20416513090428276, "presets/calibrated/apple_oss.json"},
    {"chicken1", 16.542503265728584, 0.5664864059946872, "presets/calibrated/chicken1_oss.json"},
    {"chicken2", 12.946047508242565, 0.5773730601979274, "presets/calibrated/chicken2_oss.json"},
    {"cream", 0.15892000720222435, 2.6700171702595212, "presets/calibrated/cream_oss.json"},
    {"ketchup", 4.14562293438897, 0.7805059816504104, "presets/calibrated/ketchup_oss.json"},
    {"marble", 1.0000000000004607e-06, 3.352577752920014, "presets/calibrated/marble_oss.json"},
    {"potato", 8.234748040465002, 0.45593360187811866, "presets/calibrated/potato_oss.json"},
    {"skimmilk", 1.0000000000000368e-06, 3.0972443726889947, "presets/calibrated/skimmilk_oss.json"},
    {"skin1", 4.724756919096207, 0.5111812208933062, "presets/calibrated/skin1_oss.json"},
    {"skin2", 8.19797815802973, 0.26254080646891037, "presets/calibrated/skin2_oss.json"},
    {"spectralon", 8.430770075515797e-05, 3.9791894257420806, "presets/calibrated/spectralon_oss.json"},
    {"wholemilk", 1.0000000000000002e-06, 3.4028988368524278, "presets/calibrated/wholemilk_oss.json"},
    {"white_coated", 0.8737407566686181, 1.3337367642639628, "presets/calibrated/white_coated_oss.json"},
    {"paper_skin", 4.724756919096207, 0.5111812208933062, "presets/calibrated/paper_skin_oss.json"},
};
