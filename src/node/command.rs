//! A `/command` joint state as locosim's ros_impedance_controller takes it
//! ([`JointCommand`]: q_des, q̇_des, τ_ffwd, matched by name, empty fields
//! meaning zero) and the joint-impedance torque it gives.

use crate::node::input::{InputError, InputKind, JointMap};
use crate::sim::JointImpedance;

/// A joint-space command as locosim's ros_impedance_controller takes it on
/// `/command`: desired positions and velocities and feed-forward torques,
/// in model order.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCommand {
    /// Desired joint positions q_des.
    pub q_des: Vec<f64>,
    /// Desired joint velocities q̇_des.
    pub v_des: Vec<f64>,
    /// Feed-forward torques τ_ffwd.
    pub tau_ffwd: Vec<f64>,
    map: Option<JointMap>,
    scratch: [Vec<f64>; 3],
}

impl JointCommand {
    /// All zeros, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            q_des: vec![0.0; n],
            v_des: vec![0.0; n],
            tau_ffwd: vec![0.0; n],
            map: None,
            scratch: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        }
    }

    /// Takes a command message: its fields matched to `model_names` by
    /// `names` (in any order; no names at all means model order), an empty
    /// `position`, `velocity` or `effort` meaning zeros. On error (a missing
    /// joint, a field of the wrong length, a non-finite value, a name given
    /// twice, a message with no names and no values) the previous command
    /// is kept and the error names the problem.
    pub fn update(
        &mut self,
        model_names: &[String],
        names: &[String],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), InputError> {
        let n = model_names.len();
        if names.is_empty() && position.is_empty() && velocity.is_empty() && effort.is_empty() {
            return Err(InputError::new(InputKind::Empty, "command has no names and no values".into()));
        }
        let identity;
        let map = if names.is_empty() {
            identity = JointMap::new(model_names, model_names)?;
            &identity
        } else {
            if !self.map.as_ref().is_some_and(|m| m.matches(names)) {
                self.map = Some(JointMap::new(model_names, names)?);
            }
            self.map.as_ref().ok_or_else(|| InputError::new(InputKind::MissingJoint, "no joint map".into()))?
        };
        let fields = [("position", position), ("velocity", velocity), ("effort", effort)];
        for ((what, src), dst) in fields.iter().zip(self.scratch.iter_mut()) {
            dst.resize(n, 0.0);
            if src.is_empty() {
                dst.fill(0.0);
            } else {
                map.gather(what, src, dst)?;
            }
        }
        let [q, v, tau] = &mut self.scratch;
        std::mem::swap(&mut self.q_des, q);
        std::mem::swap(&mut self.v_des, v);
        std::mem::swap(&mut self.tau_ffwd, tau);
        Ok(())
    }

    /// τ = τ_ffwd + Kp(q_des − q) + Kd(q̇_des − q̇) into `out`.
    pub fn torque(&self, impedance: &JointImpedance, q: &[f64], v: &[f64], out: &mut [f64]) {
        impedance.torque(q, v, &self.q_des, &self.v_des, &self.tau_ffwd, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_command_is_matched_by_name_and_empty_fields_are_zeros() {
        let model = names(&["a", "b", "c"]);
        let mut cmd = JointCommand::zeros(3);
        cmd.update(&model, &names(&["c", "a", "b"]), &[3.0, 1.0, 2.0], &[], &[30.0, 10.0, 20.0]).unwrap();
        assert_eq!(
            (cmd.q_des.clone(), cmd.v_des.clone(), cmd.tau_ffwd.clone()),
            (vec![1.0, 2.0, 3.0], vec![0.0; 3], vec![10.0, 20.0, 30.0])
        );
        let before = cmd.clone();
        assert!(cmd.update(&model, &names(&["c", "a", "b"]), &[1.0], &[], &[]).is_err());
        assert!(cmd.update(&model, &names(&["c", "a", "b"]), &[], &[], &[f64::NAN, 0.0, 0.0]).is_err());
        assert!(cmd.update(&model, &names(&["c", "a"]), &[], &[], &[0.0, 0.0]).is_err());
        assert_eq!(cmd, before);
        // No names: model order.
        cmd.update(&model, &[], &[], &[], &[4.0, 5.0, 6.0]).unwrap();
        assert_eq!(cmd.tau_ffwd, vec![4.0, 5.0, 6.0]);
        let imp = JointImpedance::new(&[10.0; 3], &[1.0; 3]).unwrap();
        let mut out = [0.0; 3];
        cmd.torque(&imp, &[0.1, 0.0, 0.0], &[0.0, 2.0, 0.0], &mut out);
        assert_eq!(out, [4.0 - 1.0, 5.0 - 2.0, 6.0]);
    }
}
