//! The check of the runners' list options (`--levels`, `--methods`, `--modes`, ...): no item
//! given twice.

/// Fails, naming `option` and the value, when a list holds a value twice.
pub fn reject_duplicates<T: PartialEq + std::fmt::Display>(option: &str, values: &[T]) -> Result<(), String> {
    match first_duplicate(values) {
        Some(v) => Err(format!("{option}: `{v}` is given twice")),
        None => Ok(()),
    }
}

/// The first value of `values` that an earlier one equals.
pub fn first_duplicate<T: PartialEq>(values: &[T]) -> Option<&T> {
    values
        .iter()
        .enumerate()
        .find(|(i, v)| values[..*i].contains(v))
        .map(|(_, v)| v)
}
