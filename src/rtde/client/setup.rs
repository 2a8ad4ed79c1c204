//! What a setup reply means for the client: the recipe it describes, or the error naming the
//! refused names.

use crate::rtde::recipe::{IN_USE, NOT_FOUND, Recipe};
use crate::rtde::types::DataType;
use crate::rtde::{PackageType, Reply, RtdeError};

pub(super) fn unexpected(doing: &'static str, expected: PackageType, got: &Reply) -> RtdeError {
    let got = got.kind();
    RtdeError::UnexpectedPackage { doing, expected, got }
}

pub(super) fn owned(names: &[&str]) -> Vec<String> {
    names.iter().map(|&name| name.to_owned()).collect()
}

/// The recipe a setup reply describes. Refused names are an error naming them; the controller's
/// types are authoritative, but one that disagrees with shovel's table is an error too, since
/// shovel's readers assume the table.
pub(super) fn recipe_from_reply(
    doing: &'static str,
    id: u8,
    names: &[&str],
    types: &[String],
    table: fn(&str) -> Option<DataType>,
) -> Result<Recipe, RtdeError> {
    if types.len() != names.len() {
        return Err(RtdeError::TypeCount {
            doing,
            names: names.len(),
            types: types.len(),
        });
    }
    let refused = |marker: &str| -> Vec<String> {
        names
            .iter()
            .zip(types)
            .filter(|(_, ty)| *ty == marker)
            .map(|(name, _)| (*name).to_owned())
            .collect()
    };
    let not_found = refused(NOT_FOUND);
    if !not_found.is_empty() {
        return Err(RtdeError::NotFound {
            doing,
            names: not_found,
        });
    }
    let in_use = refused(IN_USE);
    if !in_use.is_empty() {
        return Err(RtdeError::InUse { doing, names: in_use });
    }
    for (&name, reported) in names.iter().zip(types) {
        match (DataType::from_name(reported), table(name)) {
            (None, _) => {
                return Err(RtdeError::UnknownType {
                    doing,
                    name: name.to_owned(),
                    reported: reported.clone(),
                });
            }
            (Some(theirs), Some(ours)) if theirs != ours => {
                return Err(RtdeError::TypeMismatch {
                    doing,
                    name: name.to_owned(),
                    expected: ours,
                    reported: theirs,
                });
            }
            _ => {}
        }
    }
    let reported = |name: &str| {
        names
            .iter()
            .position(|&n| n == name)
            .and_then(|k| types.get(k))
            .and_then(|t| DataType::from_name(t))
    };
    Recipe::with_types(id, names, reported).map_err(|names| RtdeError::NotFound { doing, names })
}
