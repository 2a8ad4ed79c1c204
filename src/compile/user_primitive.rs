//! User primitives in the compiler: the script's `offset(t, phase, p)` is asked
//! once per 2 ms sample of penetrate and drag (t ∈ [t0, t2]), ahead of the control loop, and its
//! answers become a table the compiler reads like any other [`Modifier`]. Nothing of the script
//! runs in the 500 Hz tick. Each call runs under the sandbox's bounds; a call that throws, breaks
//! a bound, returns something other than a map of finite numbers, or names an unknown key is an
//! error at the script's line.

use super::modifier::{Modifier, ModifierContext, Offset};
use crate::primitive::sandbox::engine;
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
        Ok(Tabulated {
            name: self.name.clone(),
            offsets,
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
