//! One number in a column of a text table.

/// `x` to 4 significant decimals for a table, `-` for none.
pub fn cell(x: Option<f64>) -> String {
    x.map_or_else(
        || "-".to_owned(),
        |v| format!("{:.4}", crate::number::Num(v)),
    )
}
