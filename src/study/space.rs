//! The design space of a study: parameters, their values, and a candidate design made
//! by applying values to the base design file.

use serde_saphyr::{Location as YamlLocation, Spanned};

use super::DesignError;
pub use super::row::Value;
use crate::spec::SpecError;
use crate::spec::design::{DesignFile, JointType, LoadedDesign};
use crate::spec::study::{ParameterSpec, StudyDesc};

/// As a number, for plots and optimisers (choices: their index).
pub fn numeric(v: &Value, p: &ParameterSpec) -> f64 {
    match (v, p) {
        (Value::Real(v), _) => *v,
        (Value::Count(n), _) => *n as f64,
        (Value::Choice(s), _) => choice_names(p).iter().position(|c| c == s).unwrap_or(0) as f64,
    }
}

/// The unit of a parameter's values: `m` for lengths and radii, `1` otherwise.
pub fn parameter_unit(p: &ParameterSpec) -> &'static str {
    match p {
        ParameterSpec::Length { .. } | ParameterSpec::Radius { .. } => "m",
        _ => "1",
    }
}

/// The names of a discrete parameter's choices, in order (empty if continuous).
pub fn choice_names(p: &ParameterSpec) -> Vec<String> {
    match p {
        ParameterSpec::Length { .. } | ParameterSpec::Radius { .. } => Vec::new(),
        ParameterSpec::JointType { choices, .. } => choices
            .iter()
            .map(|c| joint_type_name(*c).to_string())
            .collect(),
        ParameterSpec::JointCount { choices, .. } => {
            choices.iter().map(|c| c.to_string()).collect()
        }
        ParameterSpec::Axis { choices, .. } => {
            choices.iter().map(|c| c.name().to_string()).collect()
        }
    }
}

/// Every parameter that names a joint must name one that exists: in the base design,
/// or in the longest arm a `joint_count` parameter makes.
pub fn check_joints(desc: &StudyDesc, base: &LoadedDesign) -> Result<(), SpecError> {
    let f = &base.file;
    let base_joints = f
        .planar
        .as_ref()
        .map(|p| p.value.joints.len())
        .or_else(|| f.spatial.as_ref().map(|s| s.value.joints.len()))
        .unwrap_or(0);
    let most = desc
        .file
        .parameters
        .iter()
        .filter_map(|p| match &p.value {
            ParameterSpec::JointCount { choices, .. } => choices.iter().copied().max(),
            _ => None,
        })
        .fold(base_joints, usize::max);
    for p in &desc.file.parameters {
        let joint = match &p.value {
            ParameterSpec::Length { joint, .. }
            | ParameterSpec::JointType { joint, .. }
            | ParameterSpec::Axis { joint, .. } => *joint,
            _ => continue,
        };
        if joint > most {
            return Err(SpecError::invalid(
                desc.location_of(&p.referenced),
                format!(
                    "parameter `{}` names joint {joint}, but the arm has {most} joint{} (the base design has {base_joints}{})",
                    parameter_name(&p.value),
                    if most == 1 { "" } else { "s" },
                    if most > base_joints {
                        ", joint_count adds more"
                    } else {
                        ""
                    }
                ),
            ));
        }
    }
    Ok(())
}

pub fn parameter_name(p: &ParameterSpec) -> &str {
    match p {
        ParameterSpec::Length { name, .. }
        | ParameterSpec::Radius { name, .. }
        | ParameterSpec::JointType { name, .. }
        | ParameterSpec::JointCount { name, .. }
        | ParameterSpec::Axis { name, .. } => name,
    }
}

/// Discrete choices of a parameter (None for a continuous one).
pub fn choices(p: &ParameterSpec) -> Option<usize> {
    match p {
        ParameterSpec::Length { .. } | ParameterSpec::Radius { .. } => None,
        ParameterSpec::JointType { choices, .. } => Some(choices.len()),
        ParameterSpec::JointCount { choices, .. } => Some(choices.len()),
        ParameterSpec::Axis { choices, .. } => Some(choices.len()),
    }
}

fn joint_type_name(t: JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Prismatic => "prismatic",
    }
}

/// The value at unit coordinate u in [0, 1): continuous parameters map linearly onto
/// [min, max], discrete ones pick choice floor(u k).
pub fn value_at(p: &ParameterSpec, u: f64) -> Value {
    let u = u.clamp(0.0, 1.0);
    let pick = |k: usize| ((u * k as f64) as usize).min(k - 1);
    match p {
        ParameterSpec::Length { min, max, .. } | ParameterSpec::Radius { min, max, .. } => {
            Value::Real(min + (max - min) * u)
        }
        ParameterSpec::JointType { choices, .. } => {
            Value::Choice(joint_type_name(choices[pick(choices.len())]).to_string())
        }
        ParameterSpec::JointCount { choices, .. } => Value::Count(choices[pick(choices.len())]),
        ParameterSpec::Axis { choices, .. } => {
            Value::Choice(choices[pick(choices.len())].name().to_string())
        }
    }
}

/// The base design with these values applied: joint count first (cut, or extended by
/// copies of the last joint named `<name>_<k>`), then joint types, lengths and radii.
/// Errors say why the values do not fit the base design.
pub fn apply(
    base: &DesignFile,
    params: &[ParameterSpec],
    values: &[Value],
) -> Result<DesignFile, DesignError> {
    let mut d = base.clone();
    let needs_planar = params
        .iter()
        .any(|p| !matches!(p, ParameterSpec::Radius { .. } | ParameterSpec::Axis { .. }));
    if params
        .iter()
        .any(|p| matches!(p, ParameterSpec::Axis { .. }))
        && d.spatial.as_ref().is_none_or(|s| s.value.dh.is_some())
    {
        return Err(DesignError::AxisNeedsOriginAxis);
    }
    if needs_planar && d.planar.is_none() {
        return Err(DesignError::NeedsPlanarBase);
    }
    // Home and home_deg are per joint: a changed joint count or type invalidates them.
    let mut reset_home = false;
    for (p, v) in params.iter().zip(values) {
        if let (ParameterSpec::JointCount { .. }, Value::Count(n)) = (p, v) {
            let joints = &mut d.planar.as_mut().expect("checked").value.joints;
            if *n < joints.len() {
                joints.truncate(*n);
            }
            let last = joints.last().cloned().ok_or(DesignError::NoJoints)?;
            let mut k = 1;
            while joints.len() < *n {
                let mut j = last.clone();
                let stem = j.value.name.clone().unwrap_or_else(|| "joint".into());
                j.value.name = Some(format!("{stem}_{k}"));
                joints.push(j);
                k += 1;
            }
            reset_home = true;
        }
    }
    for (p, v) in params.iter().zip(values) {
        match (p, v) {
            (ParameterSpec::JointType { joint, .. }, Value::Choice(c)) => {
                let joints = &mut d.planar.as_mut().expect("checked").value.joints;
                if let Some(j) = joints.get_mut(joint - 1) {
                    j.value.kind = if c == "prismatic" {
                        JointType::Prismatic
                    } else {
                        JointType::Revolute
                    };
                    if j.value.kind == JointType::Prismatic && j.value.limits.upper.is_none() {
                        // A prismatic joint needs a bounded stroke: up to its link length.
                        j.value.limits.lower = Some(0.0);
                        j.value.limits.upper = Some(j.value.length.value);
                        j.value.limits.lower_deg = None;
                        j.value.limits.upper_deg = None;
                    }
                    reset_home = true;
                }
            }
            (ParameterSpec::Length { joint, .. }, Value::Real(l)) => {
                let joints = &mut d.planar.as_mut().expect("checked").value.joints;
                if let Some(j) = joints.get_mut(joint - 1) {
                    j.value.length.value = *l;
                }
            }
            (ParameterSpec::Axis { joint, choices, .. }, Value::Choice(c)) => {
                let joints = &mut d.spatial.as_mut().expect("checked").value.joints;
                let choice = choices.iter().find(|a| a.name() == c).copied();
                if let (Some(j), Some(a)) = (joints.get_mut(joint - 1), choice) {
                    j.value.axis = Some(Spanned::new(
                        a.vector(),
                        YamlLocation::UNKNOWN,
                        YamlLocation::UNKNOWN,
                    ));
                }
            }
            (ParameterSpec::Radius { .. }, Value::Real(r)) => {
                let set = |radius: &mut Option<Spanned<f64>>| {
                    *radius = Some(Spanned::new(
                        *r,
                        YamlLocation::UNKNOWN,
                        YamlLocation::UNKNOWN,
                    ));
                };
                if let Some(p) = d.planar.as_mut() {
                    p.value
                        .joints
                        .iter_mut()
                        .for_each(|j| set(&mut j.value.radius));
                }
                if let Some(s) = d.spatial.as_mut() {
                    s.value
                        .joints
                        .iter_mut()
                        .for_each(|j| set(&mut j.value.radius));
                }
            }
            _ => {}
        }
    }
    if reset_home {
        d.home = None;
        d.home_deg = None;
    }
    Ok(d)
}
