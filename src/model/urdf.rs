//! URDF → [`Model`]. urdf-rs stays at this edge: nothing else in the crate
//! sees its types.

use std::collections::HashMap;

use nalgebra::{DVector, Matrix3, Vector3};

use super::{Axis, Frame, FrameKind, JointId, JointKind, JointModel, Limits, Model};
use crate::error::{Error, Result};
use crate::spatial::{Inertia, Se3};

fn pose(p: &urdf_rs::Pose) -> Se3 {
    Se3::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn finite_pose(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().chain(p.rpy.0.iter()).all(|v| v.is_finite())
}

/// The link's inertia in the link frame, checked.
fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let i = &link.inertial;
    let m = i.mass.value;
    let t = &i.inertia;
    let values = [m, t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz];
    if !values.iter().all(|v| v.is_finite()) || !finite_pose(&i.origin) {
        return Err(Error::NonFinite { what: format!("inertial of link `{}`", link.name) });
    }
    if m < 0.0 {
        return Err(Error::NegativeMass { link: link.name.clone(), mass: m });
    }
    let rot = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let all_zero = values[1..].iter().all(|v| *v == 0.0);
    // A massless link may have no inertia at all; anything with a tensor must
    // have a positive-definite one.
    if !(m == 0.0 && all_zero) && rot.cholesky().is_none() {
        return Err(Error::InertiaNotPositiveDefinite {
            link: link.name.clone(),
            ixx: t.ixx,
            iyy: t.iyy,
            izz: t.izz,
            ixy: t.ixy,
            ixz: t.ixz,
            iyz: t.iyz,
        });
    }
    let origin = pose(&i.origin);
    Ok(Inertia::new(m, Vector3::zeros(), rot).transformed(&origin))
}

pub(super) fn build(robot: &urdf_rs::Robot) -> Result<Model> {
    // Names must be unique: frames are looked up by name.
    let mut seen: HashMap<&str, ()> = HashMap::new();
    for name in robot.links.iter().map(|l| l.name.as_str()).chain(robot.joints.iter().map(|j| j.name.as_str())) {
        if seen.insert(name, ()).is_some() {
            return Err(Error::DuplicateName { name: name.to_string() });
        }
    }
    let link_index: HashMap<&str, usize> = robot.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();

    // Parent joint of each link, children joints of each link (file order).
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic | urdf_rs::JointType::Fixed => {}
            ref other => return Err(Error::UnsupportedJoint { joint: j.name.clone(), kind: format!("{other:?}").to_lowercase() }),
        }
        let p = *link_index
            .get(j.parent.link.as_str())
            .ok_or_else(|| Error::MissingParent { joint: j.name.clone(), link: j.parent.link.clone() })?;
        let c = *link_index
            .get(j.child.link.as_str())
            .ok_or_else(|| Error::MissingChild { joint: j.name.clone(), link: j.child.link.clone() })?;
        if let Some(other) = parent_joint[c] {
            return Err(Error::KinematicLoop {
                link: j.child.link.clone(),
                joint: j.name.clone(),
                other: robot.joints[other].name.clone(),
            });
        }
        if p == c {
            return Err(Error::KinematicLoop { link: j.child.link.clone(), joint: j.name.clone(), other: j.name.clone() });
        }
        parent_joint[c] = Some(ji);
        child_joints[p].push(ji);
    }
    // Children in the order Pinocchio (through urdfdom's map of joints)
    // visits them: by joint name.
    for children in &mut child_joints {
        children.sort_by(|a, b| robot.joints[*a].name.cmp(&robot.joints[*b].name));
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() != 1 {
        // With every link having at most one parent, zero roots means a cycle.
        if roots.is_empty() {
            if let Some(j) = robot.joints.first() {
                return Err(Error::KinematicLoop { link: j.child.link.clone(), joint: j.name.clone(), other: j.name.clone() });
            }
        }
        return Err(Error::Root { found: roots.iter().map(|&l| robot.links[l].name.clone()).collect() });
    }
    let root = roots[0];

    let mut model = Model {
        name: robot.name.clone(),
        nq: 0,
        nv: 0,
        njoints: 1,
        names: vec!["universe".to_string()],
        parents: vec![0],
        joints: vec![JointModel { kind: JointKind::Revolute, axis: Axis::Z }],
        jointPlacements: vec![Se3::identity()],
        inertias: vec![Inertia::zero()],
        frames: Vec::new(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        limits: Limits { lower: DVector::zeros(0), upper: DVector::zeros(0), velocity: DVector::zeros(0), effort: DVector::zeros(0) },
        supports: vec![Vec::new()],
        jconst: Vec::new(),
        body: Vec::new(),
        body_c: Vec::new(),
        body_pl_c: Vec::new(),
        crb_flow: Vec::new(),
        subtree_end: Vec::new(),
    };
    let (mut lower, mut upper, mut vel, mut eff) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());

    // The root link is the universe body (its inertia does not move).
    model.frames.push(Frame { name: robot.links[root].name.clone(), parent: 0, placement: Se3::identity(), kind: FrameKind::Body });

    // Every link must hang from the root: with at most one parent per link,
    // an unreachable link sits on a cycle.
    let mut visited = vec![false; robot.links.len()];
    let mut todo = vec![root];
    while let Some(link) = todo.pop() {
        visited[link] = true;
        for &ji in &child_joints[link] {
            todo.push(link_index[robot.joints[ji].child.link.as_str()]);
        }
    }
    if let Some(l) = visited.iter().position(|v| !v) {
        return Err(Error::KinematicLoop {
            link: robot.links[l].name.clone(),
            joint: parent_joint[l].map(|j| robot.joints[j].name.clone()).unwrap_or_default(),
            other: String::from("(a cycle not connected to the root)"),
        });
    }
    link_inertia(&robot.links[root])?;

    // Depth-first walk over joints: (URDF joint, body joint id, placement of
    // the parent link in that body's joint frame).
    let mut stack: Vec<(usize, JointId, Se3)> = Vec::new();
    for &ji in child_joints[root].iter().rev() {
        stack.push((ji, 0, Se3::identity()));
    }
    while let Some((ji, body, jMparent_link)) = stack.pop() {
        let j = &robot.joints[ji];
        let child = link_index[j.child.link.as_str()];
        let jMo = jMparent_link.compose(&pose(&j.origin));
        let (child_body, jMchild) = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                model.frames.push(Frame { name: j.name.clone(), parent: body, placement: jMo, kind: FrameKind::FixedJoint });
                (body, jMo)
            }
            _ => {
                let a = Vector3::new(j.axis.xyz.0[0], j.axis.xyz.0[1], j.axis.xyz.0[2]);
                let norm = a.norm();
                if !norm.is_finite() || norm < 1e-12 {
                    return Err(Error::BadJoint { joint: j.name.clone(), reason: format!("axis {:?} has no direction", j.axis.xyz.0) });
                }
                let kind = if j.joint_type == urdf_rs::JointType::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
                let id = model.njoints;
                model.njoints += 1;
                model.names.push(j.name.clone());
                model.parents.push(body);
                model.joints.push(JointModel { kind, axis: Axis::from_unit(a / norm) });
                model.jointPlacements.push(jMo);
                model.inertias.push(Inertia::zero());
                let mut support = model.supports[body].clone();
                support.push(id);
                model.supports.push(support);
                let l = &j.limit;
                if j.joint_type == urdf_rs::JointType::Continuous {
                    lower.push(f64::NEG_INFINITY);
                    upper.push(f64::INFINITY);
                } else {
                    lower.push(l.lower);
                    upper.push(l.upper);
                }
                vel.push(l.velocity);
                eff.push(l.effort);
                model.frames.push(Frame { name: j.name.clone(), parent: id, placement: Se3::identity(), kind: FrameKind::Joint });
                (id, Se3::identity())
            }
        };
        let inertia = link_inertia(&robot.links[child])?;
        if child_body != 0 {
            model.inertias[child_body] = model.inertias[child_body].add(&inertia.transformed(&jMchild));
        }
        model.frames.push(Frame { name: robot.links[child].name.clone(), parent: child_body, placement: jMchild, kind: FrameKind::Body });
        for &cj in child_joints[child].iter().rev() {
            stack.push((cj, child_body, jMchild));
        }
    }
    model.nv = model.njoints - 1;
    model.nq = model.nv;
    model.limits = Limits {
        lower: DVector::from_vec(lower),
        upper: DVector::from_vec(upper),
        velocity: DVector::from_vec(vel),
        effort: DVector::from_vec(eff),
    };
    model.update_derived();
    Ok(model)
}
