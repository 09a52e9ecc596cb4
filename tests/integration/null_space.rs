//! The dynamically consistent null-space projector N = I − JᵀΛJM⁻¹ (an
//! option beside the lab's N = I − JᵀJᵀ#): with inverse dynamics (2.1, 2.2)
//! the postural task no longer leaks into the end-effector motion, so the
//! directions the sine does not command stay still; and at rest nothing of
//! gravity is left uncompensated.

use task_space_control::experiment::metrics::compute_default;
use task_space_control::experiment::run_preset;
use task_space_control::model::load_model;

fn rms_yz(name: &str, sets: &[&str]) -> (f64, f64, f64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (_, log, outcome) = run_preset(name, &sets, load_model(None).unwrap()).unwrap();
    assert!(outcome.diverged.is_none());
    let m = compute_default(&log).unwrap();
    (m.position_error.y.rms, m.position_error.z.rms, m.position_error.norm.steady_state)
}

#[test]
fn dynamically_consistent_projector_decouples_the_postural_task() {
    for ex in ["2.1", "2.2"] {
        let (y_lab, z_lab, _) = rms_yz(ex, &[]);
        let (y_dc, z_dc, _) = rms_yz(ex, &["null_space=dynamically_consistent"]);
        // Measured (2.1): lab y 0.129 mm, z 1.076 mm; consistent y 0.018 mm, z 0.023 mm.
        assert!(z_dc < 0.2 * z_lab, "{ex}: z rms {z_dc} vs lab {z_lab}");
        assert!(z_dc < 1e-4 && y_dc < 1e-4, "{ex}: y {y_dc} z {z_dc}");
        assert!(y_lab > y_dc);
    }
}

#[test]
fn dynamically_consistent_projector_leaves_no_steady_state_error_at_rest() {
    // Constant reference, no force: the arm must hold p0 exactly.
    let (_, _, ss) = rms_yz("2.3", &["ext_force=0,0,0", "null_space=dynamically_consistent"]);
    assert!(ss < 1e-6, "steady-state error {ss}");
    let (_, _, ss) = rms_yz("2.3", &["ext_force=0,0,0", "null_space=dynamically_consistent", "controller=cartesian_id"]);
    assert!(ss < 1e-6, "steady-state error {ss}");
}
