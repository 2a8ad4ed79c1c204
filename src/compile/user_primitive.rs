//! User primitives in the compiler: the script's `offset(t, phase, p)` is asked
//! once per 2 ms sample of penetrate and drag (t ∈ [t0, t2]), ahead of the control loop, and its
//! answers become a table the compiler reads like any other [`Modifier`]. Nothing of the script
//! runs in the 500 Hz tick. Each call runs under the sandbox's bounds; a call that throws, breaks
//! a bound, returns something other than a map of finite numbers, or names an unknown key is an
//! error at the script's line.

use super::modifier::{Modifier, ModifierContext, Offset};
use crate::primitive::sandbox::{LIMITS, budget_spent, engine, with_budget};
use crate::primitive::script::OFFSET_FN;
use crate::primitive::{PrimitiveError, UserPrimitive};
use crate::trajectory::{DT, Phase};
use rhai::{CallFnOptions, Dynamic, Map, Scope};

/// The keys an offset map may have: attitude offsets (rad) and a translation of the edge in the
/// scoop frame (m). Missing keys are 0.
pub const OFFSET_KEYS: [&str; 6] = ["yaw", "pitch", "roll", "x", "y", "z"];

/// A primitive's offsets, one per sample from t0 to t2.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    name: String,
    offsets: Vec<Offset>,
}

impl Modifier for Tabulated {
    fn offset(&self, time_since_start: f64, _context: &ModifierContext) -> Offset {
        // The compiler asks at sample times k·DT (t0 = 0), the times the table was made at.
        let k = (time_since_start / DT).round();
        if k.is_finite() && k >= 0.0 {
            self.offsets.get(k as usize).copied().unwrap_or(Offset::ZERO)
        } else {
            Offset::ZERO
        }
    }

    fn name(&self) -> &str {
        &self.name
    }
}

impl UserPrimitive {
    /// Asks the script for samples 0..=k2 (t = k·DT); samples before `k1` are `penetrate`, the
    /// rest `drag` (all `penetrate` when the routine has no drag, k1 = k2), matching the phase
    /// the compiler asks its built-in modifiers with.
    pub fn tabulate(
        &self,
        context: &ModifierContext,
        k1: usize,
        k2: usize,
    ) -> Result<Tabulated, Box<PrimitiveError>> {
        let source = self.script.text();
        let params: Map = self
            .values
            .iter()
            .map(|(name, value)| (name.as_str().into(), Dynamic::from_float(*value)))
            .collect();
        let params = Dynamic::from_map(params);
        let phase_map = |phase: Phase| {
            let mut map = Map::new();
            map.insert("name".into(), phase.name().into());
            map.insert("t0".into(), Dynamic::from_float(context.t0));
            map.insert("t1".into(), Dynamic::from_float(context.t1));
            map.insert("t2".into(), Dynamic::from_float(context.t2));
            Dynamic::from_map(map)
        };
        let (penetrate, drag) = (phase_map(Phase::Penetrate), phase_map(Phase::Drag));
        let budget = LIMITS.routine_operations;
        let (offsets, _spent) = with_budget(budget, || {
            let mut scope = Scope::new();
            let mut offsets = Vec::with_capacity(k2 + 1);
            for k in 0..=k2 {
                let t = k as f64 * DT;
                let is_penetrate = k < k1 || k1 == k2;
                let (phase, phase_name) = if is_penetrate {
                    (&penetrate, "penetrate")
                } else {
                    (&drag, "drag")
                };
                let returned = engine()
                .call_fn_with_options::<Dynamic>(
                    CallFnOptions::new().eval_ast(false).rewind_scope(true),
                    &mut scope,
                    &self.script.ast,
                    OFFSET_FN,
                    (t, phase.clone(), params.clone()),
                )
                .map_err(|err| {
                    let mut e = source.eval_error(&self.name, OFFSET_FN, &err);
                    e.message = format!("{} (at t = {t:.3} s, {phase_name})", e.message);
                    if budget_spent(&err) {
                        e.message = format!(
                            "`offset` used up the routine's budget of {budget} operations by sample {k} of {} (at t = {t:.3} s, {phase_name})",
                            k2 + 1
                        );
                        e.label = "too heavy to ask every 2 ms".into();
                        e.hint = Some(
                            "every call ended: the script is bounded, but too heavy to run once per sample — do less per call (a loop of thousands of steps is too much), or precompute what does not depend on `t`"
                                .into(),
                        );
                    }
                    e
                })?;
                let offset = read_offset(returned).map_err(|message| {
                    let mut e = source.error_in(
                        &self.name,
                        source.function_span(OFFSET_FN),
                        format!("{message} (at t = {t:.3} s, {phase_name})"),
                    );
                    e.label = "returns this".into();
                    e.hint = Some(
                        "`offset` returns a map of finite numbers with keys among yaw, pitch, roll \
                     (rad) and x, y, z (m, scoop frame), e.g. `#{ yaw: 0.1, z: 0.0 }`"
                            .into(),
                    );
                    e
                })?;
                offsets.push(offset);
            }
            Ok::<_, Box<PrimitiveError>>(offsets)
        });
        Ok(Tabulated {
            name: self.name.clone(),
            offsets: offsets?,
        })
    }
}

/// `#{ yaw, pitch, roll, x, y, z }` (missing keys 0, integers accepted) → an offset.
fn read_offset(returned: Dynamic) -> Result<Offset, String> {
    let type_name = returned.type_name();
    let Some(map) = returned.try_cast::<Map>() else {
        return Err(format!("`offset` returned {type_name}, not a map"));
    };
    let mut values = [0.0; 6];
    for (key, value) in &map {
        let Some(slot) = OFFSET_KEYS.iter().position(|k| *k == key.as_str()) else {
            let known = OFFSET_KEYS.join(", ");
            let guess = crate::diag::suggest(key, OFFSET_KEYS)
                .map_or(String::new(), |s| format!("; did you mean `{s}`?"));
            return Err(format!(
                "`offset` returned the key `{key}`, which is not one of {known}{guess}"
            ));
        };
        let number = value
            .as_float()
            .ok()
            .or_else(|| value.as_int().ok().map(|i| i as f64));
        match number {
            Some(n) if n.is_finite() => values[slot] = n,
            Some(n) => return Err(format!("`offset` returned {key} = {n}, which is not finite")),
            None => {
                return Err(format!(
                    "`offset` returned {key} = {value} ({}), not a number",
                    value.type_name()
                ));
            }
        }
    }
    let [yaw, pitch, roll, x, y, z] = values;
    Ok(Offset {
        yaw,
        pitch,
        roll,
        translation: nalgebra::Vector3::new(x, y, z),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitive::Script;
    use crate::source::{FileId, Span};
    use std::sync::Arc;

    /// yaw = t, x = p.gain, z = 1 while dragging: what the table holds shows which time, phase
    /// and parameters each sample was asked with.
    fn probe() -> UserPrimitive {
        let text = "fn params() { #{ gain: \"m\" } }\n\
                    fn offset(t, phase, p) {\n\
                    let z = if phase.name == \"drag\" { 1.0 } else { 0.0 };\n\
                    #{ yaw: t, x: p.gain, z: z, roll: phase.t2 }\n}\n";
        let script = Script::load(FileId::default(), "probe.rhai", text).expect("the probe loads");
        UserPrimitive {
            name: "probe".into(),
            script: Arc::new(script),
            values: vec![("gain".into(), 0.25)],
            span: Span::new(FileId::default(), 0..0),
        }
    }

    fn context(k1: usize, k2: usize) -> ModifierContext {
        ModifierContext {
            phase: Phase::Penetrate,
            t0: 0.0,
            t1: k1 as f64 * DT,
            t2: k2 as f64 * DT,
        }
    }

    /// Sample k is asked at t = k·DT, as `penetrate` before k1 and `drag` from k1 to k2, with
    /// the routine's parameter values and the phase times; the table answers the compiler at the
    /// same times, and nothing outside [t0, t2].
    #[test]
    fn a_primitive_is_asked_once_per_sample_with_its_time_phase_and_parameters() {
        let (k1, k2) = (3, 6);
        let table = probe().tabulate(&context(k1, k2), k1, k2).expect("tabulates");
        assert_eq!(table.name(), "probe");
        for k in 0..=k2 {
            let offset = table.offset(k as f64 * DT, &context(k1, k2));
            assert_eq!(offset.yaw, k as f64 * DT, "sample {k}");
            assert_eq!(offset.roll, k2 as f64 * DT);
            let expected_z = if k < k1 { 0.0 } else { 1.0 };
            assert_eq!(
                offset.translation,
                nalgebra::Vector3::new(0.25, 0.0, expected_z),
                "sample {k}"
            );
        }
        assert_eq!(table.offset((k2 + 1) as f64 * DT, &context(k1, k2)), Offset::ZERO);
        assert_eq!(table.offset(-DT, &context(k1, k2)), Offset::ZERO);
        assert_eq!(table.offset(f64::NAN, &context(k1, k2)), Offset::ZERO);
    }

    /// Without a drag (k1 = k2) every sample, t2's included, is asked as `penetrate`.
    #[test]
    fn without_a_drag_every_sample_is_penetrate() {
        let table = probe().tabulate(&context(4, 4), 4, 4).expect("tabulates");
        for k in 0..=4 {
            assert_eq!(
                table.offset(k as f64 * DT, &context(4, 4)).translation.z,
                0.0,
                "sample {k}"
            );
        }
    }

    #[test]
    fn offset_maps_are_lenient_about_integers_and_strict_about_keys() {
        let map = |pairs: &[(&str, Dynamic)]| {
            Dynamic::from_map(pairs.iter().map(|(k, v)| ((*k).into(), v.clone())).collect())
        };
        let offset = read_offset(map(&[
            ("yaw", Dynamic::from_int(0)),
            ("z", Dynamic::from_float(0.5)),
        ]));
        assert_eq!(
            offset,
            Ok(Offset {
                translation: nalgebra::Vector3::new(0.0, 0.0, 0.5),
                ..Offset::ZERO
            })
        );
        let typo = read_offset(map(&[("yew", Dynamic::from_float(0.1))])).unwrap_err();
        assert!(typo.contains("did you mean `yaw`"), "{typo}");
        let nan = read_offset(map(&[("roll", Dynamic::from_float(f64::NAN))])).unwrap_err();
        assert!(nan.contains("not finite"), "{nan}");
        let not_map = read_offset(Dynamic::from_float(1.0)).unwrap_err();
        assert!(not_map.contains("not a map"), "{not_map}");
    }
}
