//! Integer arguments read by name (`#[pyo3(from_py_with = args::NAME)]`): a value out of the
//! argument's range raises `OverflowError` and a non-integer `TypeError`, each naming the
//! argument (and the range) in its message on every Python version.

use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;

/// `obj` as an integer argument `name` of `min..=max`.
fn int<T: TryFrom<i128>>(obj: &Bound<'_, PyAny>, name: &str, min: i128, max: i128) -> PyResult<T> {
    let range = || PyOverflowError::new_err(format!("{name} = {obj}: out of range, must be in {min}..={max}"));
    let i: i128 = obj.extract().map_err(|e: PyErr| {
        if e.is_instance_of::<PyOverflowError>(obj.py()) {
            range()
        } else {
            PyTypeError::new_err(format!("{name}: expected an integer, got {obj:?}"))
        }
    })?;
    T::try_from(i).map_err(|_| range())
}

/// One reader per integer argument of the package: `NAME: TYPE`.
macro_rules! int_args {
    ($($name:ident: $t:ty),* $(,)?) => {$(
        #[doc = concat!("The `", stringify!($name), "` argument (", stringify!($t), ").")]
        pub fn $name(obj: &Bound<'_, PyAny>) -> PyResult<$t> {
            int(obj, stringify!($name), <$t>::MIN as i128, <$t>::MAX as i128)
        }
    )*};
}

int_args!(seed: u64);
