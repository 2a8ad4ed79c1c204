//! Recipes: offsets are the running sum of field sizes, accessors check length and type, and
//! pack / unpack agree with the accessors byte for byte.

use super::*;

/// shovel's register protocol input recipe: command, sequence, joint target.
const INPUTS: &[&str] = &crate::robot::program::registers::INPUT_NAMES;

#[test]
fn offsets_are_the_running_sum_of_field_sizes() {
    let names = [
        "timestamp",
        "actual_q",
        "robot_mode",
        "joint_mode",
        "actual_digital_input_bits",
        "payload_cog",
    ];
    let recipe = Recipe::outputs(1, &names).unwrap();
    let offsets: Vec<_> = recipe.fields.iter().map(|f| f.offset).collect();
    assert_eq!(offsets, [0, 8, 56, 60, 84, 92]);
    assert_eq!(recipe.size, 92 + 24);
    let inputs = Recipe::inputs(2, INPUTS).unwrap();
    assert_eq!(inputs.size, 4 + 4 + 6 * 8);
    assert_eq!(inputs.fields[2].offset, 8);
}

#[test]
fn unknown_names_are_all_reported() {
    assert_eq!(
        Recipe::outputs(1, &["timestamp", "actual_foo", "input_int_register_99"]),
        Err(vec![
            "actual_foo".to_string(),
            "input_int_register_99".to_string()
        ])
    );
    assert_eq!(
        Recipe::inputs(1, &["actual_q"]),
        Err(vec!["actual_q".to_string()])
    );
}

#[test]
fn accessors_read_big_endian_fields_at_their_offsets() {
    let recipe = Recipe::outputs(1, &["timestamp", "actual_q", "robot_mode", "runtime_state"]).unwrap();
    let mut payload = vec![0x3f, 0xf8, 0, 0, 0, 0, 0, 0]; // 1.5
    for k in 0..6 {
        payload.extend_from_slice(&f64::from(k).to_be_bytes());
    }
    payload.extend_from_slice(&[0xff, 0xff, 0xff, 0xff]); // -1
    payload.extend_from_slice(&[0x00, 0x00, 0x00, 0x02]); // 2 PLAYING
    assert_eq!(recipe.read_f64(&payload, 0), Ok(1.5));
    assert_eq!(
        recipe.read_vector6(&payload, 1),
        Ok([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    );
    assert_eq!(recipe.read_i32(&payload, 2), Ok(-1));
    assert_eq!(recipe.read_u32(&payload, 3), Ok(2));
    assert_eq!(recipe.index_of("robot_mode"), Some(2));
    assert_eq!(recipe.index_of("safety_mode"), None);
}

#[test]
fn accessors_refuse_wrong_types_indices_and_payload_lengths() {
    let recipe = Recipe::outputs(1, &["timestamp", "actual_q"]).unwrap();
    let payload = vec![0; recipe.size];
    assert_eq!(
        recipe.read_f64(&payload, 1),
        Err(FieldError::WrongType {
            name: "actual_q".into(),
            actual: DataType::Vector6d,
            requested: DataType::Double
        })
    );
    assert_eq!(
        recipe.read_f64(&payload, 2),
        Err(FieldError::NoField {
            recipe: 1,
            index: 2,
            count: 2
        })
    );
    assert_eq!(
        recipe.read_f64(&payload[1..], 0),
        Err(FieldError::PayloadSize {
            recipe: 1,
            expected: 56,
            got: 55
        })
    );
    let mut short = vec![0; 8];
    assert!(
        recipe.write_f64(&mut short, 0, 1.0).is_err(),
        "writes need a whole payload buffer"
    );
}

#[test]
fn writers_fill_a_preallocated_payload_that_unpacks_to_the_values() {
    let recipe = Recipe::inputs(4, INPUTS).unwrap();
    let mut buf = vec![0; recipe.size];
    let half_pi = std::f64::consts::FRAC_PI_2;
    let q = [0.0, -half_pi, half_pi, -half_pi, -half_pi, 0.0];
    recipe.write_i32(&mut buf, 0, 1).unwrap();
    recipe.write_i32(&mut buf, 1, 42).unwrap();
    for (k, &qk) in q.iter().enumerate() {
        recipe.write_f64(&mut buf, 2 + k, qk).unwrap();
    }
    assert_eq!(&buf[..8], &[0, 0, 0, 1, 0, 0, 0, 42]);
    let values = recipe.unpack(&buf).unwrap();
    let mut expected = vec![Value::Int32(1), Value::Int32(42)];
    expected.extend(q.iter().map(|&x| Value::Double(x)));
    assert_eq!(values, expected);
    assert_eq!(recipe.pack(&expected).unwrap(), buf);
}

#[test]
fn vector_and_bool_writers_match_pack() {
    let recipe = Recipe::inputs(1, &["external_force_torque", "input_bit_register_64"]).unwrap();
    let mut buf = vec![0; recipe.size];
    recipe
        .write_vector6(&mut buf, 0, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
        .unwrap();
    recipe.write_bool(&mut buf, 1, true).unwrap();
    let packed = recipe
        .pack(&[Value::Vector6d([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), Value::Bool(true)])
        .unwrap();
    assert_eq!(buf, packed);
    assert_eq!(recipe.read_bool(&buf, 1), Ok(true));
}

#[test]
fn pack_and_unpack_check_counts_types_and_length() {
    let recipe = Recipe::outputs(3, &["timestamp", "safety_status_bits"]).unwrap();
    assert_eq!(
        recipe.pack(&[Value::Double(0.0)]),
        Err(FieldError::ValueCount {
            recipe: 3,
            expected: 2,
            got: 1
        })
    );
    assert!(matches!(
        recipe.pack(&[Value::Double(0.0), Value::Int32(4)]),
        Err(FieldError::WrongType { .. })
    ));
    assert!(recipe.unpack(&[0; 11]).is_err());
    assert_eq!(
        recipe.unpack(&[0; 12]).unwrap(),
        [Value::Double(0.0), Value::Uint32(0)]
    );
}
