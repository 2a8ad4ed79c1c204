//! Recipes: the ordered variable list of a data package, with each field's type and byte offset.
//! Reading or writing one field is a bounds-checked copy at a precomputed offset, so the 500 Hz
//! loop touches no allocator; [`Recipe::pack`] / [`Recipe::unpack`] build and take apart whole
//! payloads as [`Value`]s for setup code, the emulator and tests.

use super::types::{DataType, Value, be, doubles, input_type, output_type};

/// The type string a setup reply gives for a name the controller does not know.
pub const NOT_FOUND: &str = "NOT_FOUND";
/// The type string a setup-inputs reply gives for a name another client or a fieldbus controls.
pub const IN_USE: &str = "IN_USE";

/// One variable of a recipe.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub ty: DataType,
    /// Byte offset in the data payload (the bytes after the recipe id).
    pub offset: usize,
}

/// An output or input recipe: the id the controller gave it, its fields in wire order, and
/// `size`, the payload length in bytes (recipe id byte not included).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recipe {
    pub id: u8,
    pub fields: Vec<Field>,
    pub size: usize,
}

/// Why a field could not be read, written, packed or unpacked.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FieldError {
    #[error("recipe {recipe} has {count} fields, there is no field {index}")]
    NoField { recipe: u8, index: usize, count: usize },
    #[error("`{name}` is {actual}, not {requested}")]
    WrongType {
        name: String,
        actual: DataType,
        requested: DataType,
    },
    #[error("a payload of recipe {recipe} is {expected} bytes, got {got}")]
    PayloadSize { recipe: u8, expected: usize, got: usize },
    #[error("recipe {recipe} has {expected} fields, got {got} values")]
    ValueCount { recipe: u8, expected: usize, got: usize },
}

impl Recipe {
    /// An output recipe over the controller's output table; `Err` lists the unknown names.
    pub fn outputs(id: u8, names: &[&str]) -> Result<Recipe, Vec<String>> {
        Recipe::with_types(id, names, output_type)
    }

    /// An input recipe over the controller's input table; `Err` lists the unknown names.
    pub fn inputs(id: u8, names: &[&str]) -> Result<Recipe, Vec<String>> {
        Recipe::with_types(id, names, input_type)
    }

    /// A recipe whose types come from `lookup`; `Err` lists the names it does not know.
    pub fn with_types(
        id: u8,
        names: &[&str],
        lookup: impl Fn(&str) -> Option<DataType>,
    ) -> Result<Recipe, Vec<String>> {
        let mut fields = Vec::with_capacity(names.len());
        let mut unknown = Vec::new();
        let mut offset = 0;
        for &name in names {
            match lookup(name) {
                Some(ty) => {
                    fields.push(Field {
                        name: name.to_owned(),
                        ty,
                        offset,
                    });
                    offset += ty.size();
                }
                None => unknown.push(name.to_owned()),
            }
        }
        if unknown.is_empty() {
            Ok(Recipe {
                id,
                fields,
                size: offset,
            })
        } else {
            Err(unknown)
        }
    }

    /// The position of `name` in the recipe, to look up once and use every cycle.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|field| field.name == name)
    }

    /// The bytes of field `index` in `payload`, checking the payload length and the field type.
    fn slot<'p>(&self, payload: &'p [u8], index: usize, ty: DataType) -> Result<&'p [u8], FieldError> {
        let field = self.field(index, ty, payload.len())?;
        payload
            .get(field.offset..field.offset + ty.size())
            .ok_or(self.size_error(payload.len()))
    }

    fn slot_mut<'p>(
        &self,
        buf: &'p mut [u8],
        index: usize,
        ty: DataType,
    ) -> Result<&'p mut [u8], FieldError> {
        let field = self.field(index, ty, buf.len())?;
        let error = self.size_error(buf.len());
        buf.get_mut(field.offset..field.offset + ty.size()).ok_or(error)
    }

    fn field(&self, index: usize, ty: DataType, payload_len: usize) -> Result<&Field, FieldError> {
        if payload_len != self.size {
            return Err(self.size_error(payload_len));
        }
        let field = self.fields.get(index).ok_or(FieldError::NoField {
            recipe: self.id,
            index,
            count: self.fields.len(),
        })?;
        if field.ty != ty {
            return Err(FieldError::WrongType {
                name: field.name.clone(),
                actual: field.ty,
                requested: ty,
            });
        }
        Ok(field)
    }

    fn size_error(&self, got: usize) -> FieldError {
        FieldError::PayloadSize {
            recipe: self.id,
            expected: self.size,
            got,
        }
    }

    /// A DOUBLE field.
    pub fn read_f64(&self, payload: &[u8], index: usize) -> Result<f64, FieldError> {
        let [x] = doubles::<1>(self.slot(payload, index, DataType::Double)?).unwrap_or_default();
        Ok(x)
    }

    /// A VECTOR6D field (joint vectors, poses, wrenches).
    pub fn read_vector6(&self, payload: &[u8], index: usize) -> Result<[f64; 6], FieldError> {
        Ok(doubles::<6>(self.slot(payload, index, DataType::Vector6d)?).unwrap_or_default())
    }

    /// A VECTOR3D field.
    pub fn read_vector3(&self, payload: &[u8], index: usize) -> Result<[f64; 3], FieldError> {
        Ok(doubles::<3>(self.slot(payload, index, DataType::Vector3d)?).unwrap_or_default())
    }

    /// An INT32 field (modes, integer registers).
    pub fn read_i32(&self, payload: &[u8], index: usize) -> Result<i32, FieldError> {
        let bytes = self.slot(payload, index, DataType::Int32)?;
        Ok(i32::from_be_bytes(be(bytes, 0).unwrap_or_default()))
    }

    /// A UINT32 field (status bits, runtime state).
    pub fn read_u32(&self, payload: &[u8], index: usize) -> Result<u32, FieldError> {
        let bytes = self.slot(payload, index, DataType::Uint32)?;
        Ok(u32::from_be_bytes(be(bytes, 0).unwrap_or_default()))
    }

    /// A UINT64 field (digital I/O bits).
    pub fn read_u64(&self, payload: &[u8], index: usize) -> Result<u64, FieldError> {
        let bytes = self.slot(payload, index, DataType::Uint64)?;
        Ok(u64::from_be_bytes(be(bytes, 0).unwrap_or_default()))
    }

    /// A BOOL field (bit registers); any non-zero byte is true.
    pub fn read_bool(&self, payload: &[u8], index: usize) -> Result<bool, FieldError> {
        Ok(self
            .slot(payload, index, DataType::Bool)?
            .first()
            .is_some_and(|&b| b != 0))
    }

    /// Writes a DOUBLE field into a payload buffer of exactly `size` bytes.
    pub fn write_f64(&self, buf: &mut [u8], index: usize, value: f64) -> Result<(), FieldError> {
        self.slot_mut(buf, index, DataType::Double)?
            .copy_from_slice(&value.to_be_bytes());
        Ok(())
    }

    /// Writes a VECTOR6D field.
    pub fn write_vector6(&self, buf: &mut [u8], index: usize, value: [f64; 6]) -> Result<(), FieldError> {
        let slot = self.slot_mut(buf, index, DataType::Vector6d)?;
        for (chunk, x) in slot.chunks_exact_mut(8).zip(value) {
            chunk.copy_from_slice(&x.to_be_bytes());
        }
        Ok(())
    }

    /// Writes an INT32 field.
    pub fn write_i32(&self, buf: &mut [u8], index: usize, value: i32) -> Result<(), FieldError> {
        self.slot_mut(buf, index, DataType::Int32)?
            .copy_from_slice(&value.to_be_bytes());
        Ok(())
    }

    /// Writes a UINT32 field.
    pub fn write_u32(&self, buf: &mut [u8], index: usize, value: u32) -> Result<(), FieldError> {
        self.slot_mut(buf, index, DataType::Uint32)?
            .copy_from_slice(&value.to_be_bytes());
        Ok(())
    }

    /// Writes a BOOL field.
    pub fn write_bool(&self, buf: &mut [u8], index: usize, value: bool) -> Result<(), FieldError> {
        self.slot_mut(buf, index, DataType::Bool)?
            .copy_from_slice(&[u8::from(value)]);
        Ok(())
    }

    /// A whole payload from one value per field, in order and of the field's type.
    pub fn pack(&self, values: &[Value]) -> Result<Vec<u8>, FieldError> {
        if values.len() != self.fields.len() {
            return Err(FieldError::ValueCount {
                recipe: self.id,
                expected: self.fields.len(),
                got: values.len(),
            });
        }
        let mut out = Vec::with_capacity(self.size);
        for (field, value) in self.fields.iter().zip(values) {
            if value.data_type() != field.ty {
                return Err(FieldError::WrongType {
                    name: field.name.clone(),
                    actual: field.ty,
                    requested: value.data_type(),
                });
            }
            value.encode(&mut out);
        }
        Ok(out)
    }

    /// Every field of a payload of exactly `size` bytes.
    pub fn unpack(&self, payload: &[u8]) -> Result<Vec<Value>, FieldError> {
        if payload.len() != self.size {
            return Err(self.size_error(payload.len()));
        }
        self.fields
            .iter()
            .map(|field| {
                payload
                    .get(field.offset..field.offset + field.ty.size())
                    .and_then(|bytes| Value::decode(field.ty, bytes))
                    .ok_or(self.size_error(payload.len()))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests;
