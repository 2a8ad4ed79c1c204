//! Reading a controller (`raic` or `impedance`) out of its value tree, with its range
//! checks: gains > 0, percentages in [0, 100].

use super::equipment::item_parts;
use super::fields::{Bound, Fields};
use super::tree::{Node, NodeKind};
use crate::diag::Diagnostic;
use crate::routine::{Band, Controller, ControllerKind, Gain};
use crate::units::Dim;

const POSITIVE: &[Bound] = &[Bound::Above(0.0)];
const PERCENT: &[Bound] = &[Bound::AtLeast(0.0), Bound::AtMost(1.0)];
const BAND: &[Bound] = &[Bound::Above(0.0), Bound::AtMost(1.0)];

pub fn read_controller(node: &Node, diags: &mut Vec<Diagnostic>) -> Option<Controller> {
    let (name, map) = item_parts(node);
    let map = map?;
    let mut f = Fields::new(format!("controller `{name}`"), map, node.span);
    let kind = match f.node("type").map(|n| &n.kind) {
        Some(NodeKind::Str(t)) if t == "raic" => Some(ControllerKind::Raic),
        Some(NodeKind::Str(t)) if t == "impedance" => Some(ControllerKind::Impedance),
        _ => {
            diags.push(
                Diagnostic::error(
                    node.span,
                    format!("controller `{name}` is neither `raic` nor `impedance`"),
                )
                .with_hint("derive it from `raic`, `impedance` or another controller"),
            );
            None
        }
    };
    let owner = |part: &str| format!("`{part}` of controller `{name}`");
    let gain = |f: &mut Fields<'_>, key: &'static str, dims: (Dim, Dim), diags: &mut Vec<Diagnostic>| {
        f.block(key, diags).and_then(|(m, span)| {
            let mut g = Fields::new(owner(key), m, span);
            let linear = g.quantity("linear", dims.0, POSITIVE, diags);
            let angular = g.quantity("angular", dims.1, POSITIVE, diags);
            g.finish(diags);
            Some(Gain {
                linear: linear?,
                angular: angular?,
            })
        })
    };
    let stiffness = gain(
        &mut f,
        "stiffness",
        (Dim::LINEAR_STIFFNESS, Dim::ANGULAR_STIFFNESS),
        diags,
    );
    let damping = gain(
        &mut f,
        "damping",
        (Dim::LINEAR_DAMPING, Dim::ANGULAR_DAMPING),
        diags,
    );
    let limits = f.block("limits", diags).and_then(|(m, span)| {
        let mut g = Fields::new(owner("limits"), m, span);
        let force = g.quantity("force", Dim::FORCE, POSITIVE, diags);
        let torque = g.quantity("torque", Dim::TORQUE, POSITIVE, diags);
        g.finish(diags);
        Some((force?, torque?))
    });
    let band = |f: &mut Fields<'_>, key: &'static str, diags: &mut Vec<Diagnostic>| {
        let (m, span) = match f.node(key) {
            // Standard impedance has no bands: D = F = I.
            None if kind == Some(ControllerKind::Impedance) => {
                return Some(Band {
                    cutoff: 0.0,
                    band: 1.0,
                });
            }
            _ => f.block(key, diags)?,
        };
        let mut g = Fields::new(owner(key), m, span);
        let cutoff = g.share("cutoff", PERCENT, diags);
        let width = g.share("band", BAND, diags);
        g.finish(diags);
        Some(Band {
            cutoff: cutoff?,
            band: width?,
        })
    };
    let feedforward = band(&mut f, "feedforward", diags);
    let feedback = band(&mut f, "feedback", diags);
    f.finish(diags);
    let (force_limit, torque_limit) = limits?;
    Some(Controller {
        name,
        kind: kind?,
        stiffness: stiffness?,
        damping: damping?,
        force_limit,
        torque_limit,
        feedforward: feedforward?,
        feedback: feedback?,
    })
}
