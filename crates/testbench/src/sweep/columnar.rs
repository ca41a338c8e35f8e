//! The studies' tables as Parquet (arrow-rs `parquet`, its column writer; no Arrow), beside
//! their CSV files: the same rows, the same column names and order, numbers as numbers, so a
//! user opens 10^5 runs in polars, pandas or DuckDB without parsing text.
//!
//! A table is any slice of rows that serialize as a flat struct (the CSV row types): each field
//! becomes a column, typed by its values ([`Cell`]): f64 -> DOUBLE, integers -> INT64, bool ->
//! BOOLEAN, text -> UTF-8 BYTE_ARRAY. A field that is an `Option` (or any row gives no value)
//! is an OPTIONAL column with nulls where the CSV has an empty field; a column that is null in
//! every row is written as an optional DOUBLE (the studies' only all-absent fields are figures).
//! The CSV number formats ([`formation_sim::csvio::debug`]) give this serializer the number
//! itself: it says it is not human-readable. The file holds no time or path, so a sweep and its
//! merged shards write the same bytes here too.

use formation_sim::error::{SimError, output_error};
use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::column::writer::{ColumnWriter, ColumnWriterImpl};
use parquet::data_type::{ByteArray, DataType};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

/// One field of one row, as the row's `Serialize` gave it.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Null,
    F64(f64),
    I64(i64),
    Bool(bool),
    Text(String),
}

/// Why a row is no table row (a nested value, an integer beyond INT64) or the file failed.
#[derive(Debug, thiserror::Error)]
pub enum ColumnarError {
    #[error("{0}")]
    Row(String),
    #[error(transparent)]
    Parquet(#[from] parquet::errors::ParquetError),
}

impl serde::ser::Error for ColumnarError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        ColumnarError::Row(msg.to_string())
    }
}

/// The columns of a table: names in field order, each with its cells and whether any row gave
/// it as an `Option`.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Columns {
    pub names: Vec<String>,
    pub cells: Vec<Vec<Cell>>,
    pub optional: Vec<bool>,
}

impl Columns {
    /// The columns of `rows` (every row must have the same fields in the same order).
    pub fn of<R: Serialize>(rows: &[R]) -> Result<Columns, ColumnarError> {
        let mut cols = Columns::default();
        for (i, row) in rows.iter().enumerate() {
            let fields = row.serialize(RowSerializer)?;
            if i == 0 {
                cols.names = fields.iter().map(|f| f.name.to_string()).collect();
                cols.cells = vec![Vec::with_capacity(rows.len()); fields.len()];
                cols.optional = vec![false; fields.len()];
            }
            if fields.len() != cols.names.len() {
                return Err(ColumnarError::Row(format!(
                    "row {i} has {} fields, the first row {}",
                    fields.len(),
                    cols.names.len()
                )));
            }
            for (c, f) in fields.into_iter().enumerate() {
                cols.optional[c] |= f.optional || f.cell == Cell::Null;
                cols.cells[c].push(f.cell);
            }
        }
        Ok(cols)
    }
}

/// Writes `rows` as the Parquet file `path` (one row group, Snappy pages); the caller's staging
/// makes it atomic like the CSV beside it.
pub fn write_parquet<R: Serialize>(path: &Path, rows: &[R]) -> Result<(), SimError> {
    let to_sim = |e: ColumnarError| output_error(path, e);
    let cols = Columns::of(rows).map_err(to_sim)?;
    let file = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
    write_columns(file, &cols).map_err(to_sim)
}

/// The column's physical type: its first value's, DOUBLE when it has none.
fn physical(cells: &[Cell]) -> Physical {
    match cells.iter().find(|c| **c != Cell::Null) {
        Some(Cell::I64(_)) => Physical::INT64,
        Some(Cell::Bool(_)) => Physical::BOOLEAN,
        Some(Cell::Text(_)) => Physical::BYTE_ARRAY,
        _ => Physical::DOUBLE,
    }
}

fn write_columns(file: std::fs::File, cols: &Columns) -> Result<(), ColumnarError> {
    let mut fields = Vec::with_capacity(cols.names.len());
    for ((name, cells), optional) in cols.names.iter().zip(&cols.cells).zip(&cols.optional) {
        let p = physical(cells);
        let mut b = Type::primitive_type_builder(name, p).with_repetition(if *optional {
            Repetition::OPTIONAL
        } else {
            Repetition::REQUIRED
        });
        if p == Physical::BYTE_ARRAY {
            b = b.with_logical_type(Some(LogicalType::String));
        }
        fields.push(Arc::new(b.build()?));
    }
    let schema = Arc::new(
        Type::group_type_builder("schema")
            .with_fields(fields)
            .build()?,
    );
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build(),
    );
    let mut writer = SerializedFileWriter::new(file, schema, props)?;
    let mut group = writer.next_row_group()?;
    let mut c = 0;
    while let Some(mut col) = group.next_column()? {
        let (name, cells) = (&cols.names[c], &cols.cells[c]);
        let def: Vec<i16> = cells.iter().map(|x| i16::from(*x != Cell::Null)).collect();
        let def = cols.optional[c].then_some(&def[..]);
        match col.untyped() {
            ColumnWriter::DoubleColumnWriter(w) => put(w, name, cells, def, |c| match c {
                Cell::F64(x) => Some(*x),
                Cell::I64(x) => Some(*x as f64),
                _ => None,
            })?,
            ColumnWriter::Int64ColumnWriter(w) => put(w, name, cells, def, |c| match c {
                Cell::I64(x) => Some(*x),
                _ => None,
            })?,
            ColumnWriter::BoolColumnWriter(w) => put(w, name, cells, def, |c| match c {
                Cell::Bool(x) => Some(*x),
                _ => None,
            })?,
            ColumnWriter::ByteArrayColumnWriter(w) => put(w, name, cells, def, |c| match c {
                Cell::Text(x) => Some(ByteArray::from(x.as_str())),
                _ => None,
            })?,
            _ => return Err(ColumnarError::Row(format!("column `{name}`: no writer"))),
        }
        col.close()?;
        c += 1;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}

/// Writes column `name`'s `cells` through its typed writer: each non-null cell as `value` makes
/// it (None: a cell of another type than the column's), `def` its definition levels (optional
/// columns: 0 where null).
fn put<T: DataType>(
    w: &mut ColumnWriterImpl<'_, T>,
    name: &str,
    cells: &[Cell],
    def: Option<&[i16]>,
    value: impl Fn(&Cell) -> Option<T::T>,
) -> Result<(), ColumnarError> {
    let mut v = Vec::with_capacity(cells.len());
    for cell in cells.iter().filter(|c| **c != Cell::Null) {
        v.push(value(cell).ok_or_else(|| {
            ColumnarError::Row(format!(
                "column `{name}`: {cell:?} among values of another type"
            ))
        })?);
    }
    w.write_batch(&v, def, None)?;
    Ok(())
}

/// One field of a row: its name, its cell, and whether it came as an `Option`.
struct Field {
    name: &'static str,
    cell: Cell,
    optional: bool,
}

/// Serializes one row (a struct of plain fields) into its fields.
struct RowSerializer;

/// Serializes one field's value into a [`Cell`] (and whether it was an `Option`).
struct CellSerializer;

type Never = serde::ser::Impossible<(Cell, bool), ColumnarError>;
type NeverRow = serde::ser::Impossible<Vec<Field>, ColumnarError>;

fn not_flat<T>(what: &str) -> Result<T, ColumnarError> {
    Err(ColumnarError::Row(format!(
        "{what}: a table's row is a struct of numbers, booleans and text"
    )))
}

/// A row's fields as its struct serializes them.
struct RowFields(Vec<Field>);

impl serde::ser::SerializeStruct for RowFields {
    type Ok = Vec<Field>;
    type Error = ColumnarError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        name: &'static str,
        value: &T,
    ) -> Result<(), ColumnarError> {
        let (cell, optional) = value.serialize(CellSerializer)?;
        self.0.push(Field {
            name,
            cell,
            optional,
        });
        Ok(())
    }
    fn end(self) -> Result<Vec<Field>, ColumnarError> {
        Ok(self.0)
    }
}

macro_rules! refuse {
    ($($f:ident($($t:ty),*)),* $(,)?) => {
        $(fn $f(self, $(_: $t),*) -> Result<Self::Ok, ColumnarError> { not_flat(stringify!($f)) })*
    };
}

impl serde::Serializer for RowSerializer {
    type Ok = Vec<Field>;
    type Error = ColumnarError;
    type SerializeSeq = NeverRow;
    type SerializeTuple = NeverRow;
    type SerializeTupleStruct = NeverRow;
    type SerializeTupleVariant = NeverRow;
    type SerializeMap = NeverRow;
    type SerializeStruct = RowFields;
    type SerializeStructVariant = NeverRow;

    fn is_human_readable(&self) -> bool {
        false
    }
    fn serialize_struct(self, _: &'static str, len: usize) -> Result<RowFields, ColumnarError> {
        Ok(RowFields(Vec::with_capacity(len)))
    }
    refuse!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Self::Ok, ColumnarError> {
        not_flat("an optional row")
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Self::Ok, ColumnarError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Self::Ok, ColumnarError> {
        not_flat("an enum row")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<NeverRow, ColumnarError> {
        not_flat("a sequence row")
    }
    fn serialize_tuple(self, _: usize) -> Result<NeverRow, ColumnarError> {
        not_flat("a tuple row")
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<NeverRow, ColumnarError> {
        not_flat("a tuple row")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<NeverRow, ColumnarError> {
        not_flat("an enum row")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<NeverRow, ColumnarError> {
        not_flat("a map row")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<NeverRow, ColumnarError> {
        not_flat("an enum row")
    }
}

impl serde::Serializer for CellSerializer {
    type Ok = (Cell, bool);
    type Error = ColumnarError;
    type SerializeSeq = Never;
    type SerializeTuple = Never;
    type SerializeTupleStruct = Never;
    type SerializeTupleVariant = Never;
    type SerializeMap = Never;
    type SerializeStruct = Never;
    type SerializeStructVariant = Never;

    fn is_human_readable(&self) -> bool {
        false
    }
    fn serialize_bool(self, v: bool) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::Bool(v), false))
    }
    fn serialize_i8(self, v: i8) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i16(self, v: i16) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i32(self, v: i32) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i64(self, v: i64) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::I64(v), false))
    }
    fn serialize_u8(self, v: u8) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_u16(self, v: u16) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_u32(self, v: u32) -> Result<Self::Ok, ColumnarError> {
        self.serialize_i64(v.into())
    }
    fn serialize_u64(self, v: u64) -> Result<Self::Ok, ColumnarError> {
        i64::try_from(v)
            .map(|v| (Cell::I64(v), false))
            .map_err(|_| ColumnarError::Row(format!("{v} does not fit an INT64 column")))
    }
    fn serialize_f32(self, v: f32) -> Result<Self::Ok, ColumnarError> {
        self.serialize_f64(v.into())
    }
    fn serialize_f64(self, v: f64) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::F64(v), false))
    }
    fn serialize_char(self, v: char) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::Text(v.to_string()), false))
    }
    fn serialize_str(self, v: &str) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::Text(v.to_string()), false))
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<Self::Ok, ColumnarError> {
        self.serialize_str(variant)
    }
    fn serialize_none(self) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::Null, true))
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<Self::Ok, ColumnarError> {
        let (cell, _) = v.serialize(self)?;
        Ok((cell, true))
    }
    fn serialize_unit(self) -> Result<Self::Ok, ColumnarError> {
        Ok((Cell::Null, true))
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Self::Ok, ColumnarError> {
        v.serialize(self)
    }
    refuse!(serialize_bytes(&[u8]), serialize_unit_struct(&'static str));
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Self::Ok, ColumnarError> {
        not_flat("an enum field")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Never, ColumnarError> {
        not_flat("a sequence field")
    }
    fn serialize_tuple(self, _: usize) -> Result<Never, ColumnarError> {
        not_flat("a tuple field")
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Never, ColumnarError> {
        not_flat("a tuple field")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Never, ColumnarError> {
        not_flat("an enum field")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Never, ColumnarError> {
        not_flat("a map field")
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Never, ColumnarError> {
        not_flat("a nested struct field")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Never, ColumnarError> {
        not_flat("an enum field")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Default)]
    struct Row {
        index: usize,
        name: String,
        #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
        e: Option<f64>,
        holds: Option<bool>,
        #[serde(serialize_with = "formation_sim::csvio::debug")]
        f: f64,
    }

    fn rows() -> Vec<Row> {
        vec![
            Row {
                index: 0,
                name: "a".into(),
                e: Some(0.1),
                holds: Some(true),
                f: 1e-7,
            },
            Row {
                index: 1,
                name: "b".into(),
                e: None,
                holds: None,
                f: 0.5,
            },
        ]
    }

    /// The CSV row types give their numbers to this serializer as numbers (not their text), an
    /// `Option` is an optional column with a null for None, and field order is column order.
    #[test]
    fn rows_become_typed_columns() {
        let c = Columns::of(&rows()).unwrap();
        assert_eq!(c.names, ["index", "name", "e", "holds", "f"]);
        assert_eq!(c.optional, [false, false, true, true, false]);
        assert_eq!(c.cells[2], [Cell::F64(0.1), Cell::Null]);
        assert_eq!(c.cells[4], [Cell::F64(1e-7), Cell::F64(0.5)]);
        assert_eq!(c.cells[0], [Cell::I64(0), Cell::I64(1)]);
        // An `Option` field is an optional column even where every row has it.
        assert_eq!(Columns::of(&rows()[..1]).unwrap().optional, c.optional);
        // The same rows as CSV keep their text form.
        let text = formation_sim::csvio::to_text(&rows()).unwrap();
        assert!(text.contains("1e-7"), "{text}");
    }

    /// A file is written and its footer lists the columns with their types; a nested row is
    /// refused with a message, not a panic.
    #[test]
    fn a_file_has_the_schema_of_its_rows() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        write_parquet(&path, &rows()).unwrap();
        let r = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
        let meta = r.metadata();
        assert_eq!(meta.file_metadata().num_rows(), 2);
        let schema = meta.file_metadata().schema_descr();
        let types: Vec<_> = (0..schema.num_columns())
            .map(|i| {
                (
                    schema.column(i).name().to_string(),
                    schema.column(i).physical_type(),
                )
            })
            .collect();
        assert_eq!(
            types,
            [
                ("index".to_string(), Physical::INT64),
                ("name".to_string(), Physical::BYTE_ARRAY),
                ("e".to_string(), Physical::DOUBLE),
                ("holds".to_string(), Physical::BOOLEAN),
                ("f".to_string(), Physical::DOUBLE),
            ]
        );
        #[derive(Serialize)]
        struct Nested {
            v: Vec<f64>,
        }
        let e = Columns::of(&[Nested { v: vec![1.0] }])
            .unwrap_err()
            .to_string();
        assert!(e.contains("a sequence field"), "{e}");
        // A column whose cells are of two types is refused, naming the column and the cell.
        #[derive(Serialize)]
        #[serde(untagged)]
        enum Either {
            Number(f64),
            Text(&'static str),
        }
        #[derive(Serialize)]
        struct Mixed {
            v: Either,
        }
        let mixed = [
            Mixed {
                v: Either::Number(1.0),
            },
            Mixed {
                v: Either::Text("two"),
            },
        ];
        let e = write_parquet(&dir.path().join("m.parquet"), &mixed)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("column `v`: Text(\"two\") among values of another type"),
            "{e}"
        );
    }
}
