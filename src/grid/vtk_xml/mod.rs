//! VTK's XML file formats (`.vts`, `.pvts`): the document, its appended
//! data and its `<DataArray>`s in every encoding VTK writes: `ascii`,
//! inline `binary` (base64) and `appended` (raw or base64), uncompressed or
//! compressed ([`binary`]), `header_type` UInt32 or UInt64, either byte
//! order, any numeric value type.
//!
//! The XML part is parsed by `roxmltree`; appended raw data is not XML (it
//! is any bytes after an `_`), so the document is cut there and parsed
//! alone, as VTK's own parser does, and the raw bytes are kept aside.
//! Every error names the file, what was expected and what was found.

pub mod binary;

use crate::error::{Error, Result};
use binary::{BlockFormat, Codec, HeaderType};
use std::path::Path;

/// A VTK XML file: its XML text, the appended data (if any) and how the
/// binary blocks are written.
pub struct XmlFile<'a> {
    pub path: &'a Path,
    pub xml: String,
    appended: Option<Appended<'a>>,
    pub format: BlockFormat,
}

/// The bytes after `<AppendedData encoding="…">`'s `_`.
struct Appended<'a> {
    base64: bool,
    bytes: &'a [u8],
}

/// One `<DataArray>`'s attributes.
#[derive(Clone, Debug)]
pub struct ArrayInfo {
    pub name: String,
    pub ty: String,
    pub components: usize,
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

impl<'a> XmlFile<'a> {
    /// Splits `bytes` into XML and appended data; `what` names the file
    /// kind in errors.
    pub fn split(path: &'a Path, bytes: &'a [u8], what: &str) -> Result<Self> {
        let bad = |found: String| Error::format(path, what, found);
        let (xml_bytes, appended) = match find(bytes, b"<AppendedData") {
            None => (bytes.to_vec(), None),
            Some(at) => {
                let gt = bytes[at..]
                    .iter()
                    .position(|&c| c == b'>')
                    .map(|p| at + p)
                    .ok_or_else(|| bad("an <AppendedData tag that never ends".into()))?;
                let tag = &bytes[at..=gt];
                let underscore = bytes[gt..]
                    .iter()
                    .position(|&c| c == b'_')
                    .map(|p| gt + p)
                    .ok_or_else(|| {
                        bad("<AppendedData> without the '_' its data starts at".into())
                    })?;
                let end = bytes
                    .windows(b"</AppendedData>".len())
                    .rposition(|w| w == b"</AppendedData>")
                    .filter(|&e| e > underscore)
                    .unwrap_or(bytes.len());
                let base64 = find(tag, b"\"raw\"").is_none();
                let mut xml = bytes[..=gt].to_vec();
                xml.extend_from_slice(b"</AppendedData></VTKFile>");
                let data = &bytes[underscore + 1..end];
                (
                    xml,
                    Some(Appended {
                        base64,
                        bytes: data,
                    }),
                )
            }
        };
        let xml = String::from_utf8(xml_bytes).map_err(|e| {
            bad(format!(
                "XML that is not UTF-8 (byte {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        let mut file = XmlFile {
            path,
            xml,
            appended,
            format: BlockFormat {
                header: HeaderType::UInt32,
                big_endian: false,
                codec: None,
            },
        };
        file.format = file.read_format(what)?;
        Ok(file)
    }

    /// The document (parsed on demand: roxmltree borrows the text).
    pub fn document(&self, what: &str) -> Result<roxmltree::Document<'_>> {
        roxmltree::Document::parse(&self.xml)
            .map_err(|e| Error::format(self.path, what, format!("XML that does not parse: {e}")))
    }

    fn read_format(&self, what: &str) -> Result<BlockFormat> {
        let doc = self.document(what)?;
        let root = doc.root_element();
        if root.tag_name().name() != "VTKFile" {
            return Err(self.error(what, format!("a root element <{}>", root.tag_name().name())));
        }
        let big_endian = match root.attribute("byte_order").unwrap_or("LittleEndian") {
            "LittleEndian" => false,
            "BigEndian" => true,
            other => {
                return Err(self.error("byte_order LittleEndian or BigEndian", format!("{other:?}")))
            }
        };
        let header = match root.attribute("header_type").unwrap_or("UInt32") {
            "UInt32" => HeaderType::UInt32,
            "UInt64" => HeaderType::UInt64,
            other => return Err(self.error("header_type UInt32 or UInt64", format!("{other:?}"))),
        };
        let codec =
            Codec::from_attribute(root.attribute("compressor").unwrap_or("")).map_err(|f| {
                self.error(
                "compressor vtkZLibDataCompressor, vtkLZ4DataCompressor or vtkLZMADataCompressor",
                f,
            )
            })?;
        Ok(BlockFormat {
            header,
            big_endian,
            codec,
        })
    }

    pub fn error(&self, expected: impl Into<String>, found: impl Into<String>) -> Error {
        Error::format(self.path, expected, found)
    }

    /// A `<DataArray>`'s name, type and components.
    pub fn info(&self, node: roxmltree::Node) -> Result<ArrayInfo> {
        let name = node.attribute("Name").unwrap_or("").to_string();
        let components = match node.attribute("NumberOfComponents") {
            None => 1,
            Some(s) => s
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|&c| (1..=64).contains(&c))
                .ok_or_else(|| {
                    self.error(
                        format!("NumberOfComponents of {name:?} between 1 and 64"),
                        format!("{s:?}"),
                    )
                })?,
        };
        Ok(ArrayInfo {
            name,
            ty: node.attribute("type").unwrap_or("").to_string(),
            components,
        })
    }

    /// The values of `node` (a `<DataArray>` of `count` values) as f64.
    pub fn values(&self, node: roxmltree::Node, count: usize) -> Result<Vec<f64>> {
        let info = self.info(node)?;
        let label = if info.name.is_empty() {
            "the points".to_string()
        } else {
            format!("{:?}", info.name)
        };
        let size = scalar_size(&info.ty).ok_or_else(|| {
            self.error(
                format!("a numeric type for {label} (Float32, Float64, Int8…UInt64)"),
                format!("type {:?}", info.ty),
            )
        })?;
        let format = node.attribute("format").unwrap_or("ascii");
        let bytes = match format {
            "ascii" => return self.ascii(node, &label, count, info.ty == "Float32"),
            "binary" => {
                let text: String = node
                    .children()
                    .filter(|c| c.is_text())
                    .filter_map(|c| c.text())
                    .collect();
                let decoded = binary::base64_streams(text.as_bytes())
                    .map_err(|f| self.error(format!("base64 binary data in {label}"), f))?;
                self.block(&decoded, &label, count * size)?
            }
            "appended" => self.appended(node, &label, count * size)?,
            other => {
                return Err(self.error(
                    format!("format ascii, binary or appended for {label}"),
                    format!("{other:?}"),
                ))
            }
        };
        Ok(convert(&bytes, &info.ty, self.format.big_endian))
    }

    fn block(&self, bytes: &[u8], label: &str, expected: usize) -> Result<Vec<u8>> {
        self.format.decode(bytes, expected).map_err(|f| {
            self.error(
                format!("{expected} bytes of {label} in a VTK binary block"),
                f,
            )
        })
    }

    /// ASCII values; a Float32 array's through f32, the value it stores.
    fn ascii(
        &self,
        node: roxmltree::Node,
        label: &str,
        count: usize,
        f32_values: bool,
    ) -> Result<Vec<f64>> {
        let mut out = Vec::with_capacity(count.min(self.xml.len() / 2 + 1));
        for c in node.children().filter(|c| c.is_text()) {
            for word in c.text().unwrap_or("").split_ascii_whitespace() {
                if out.len() == count {
                    return Err(self.error(format!("{count} values in {label}"), "more"));
                }
                let bad = || self.error(format!("ASCII numbers in {label}"), format!("{word:?}"));
                let v: f64 = if f32_values {
                    word.parse::<f32>().map_err(|_| bad())? as f64
                } else {
                    word.parse().map_err(|_| bad())?
                };
                out.push(v);
            }
        }
        if out.len() != count {
            return Err(self.error(
                format!("{count} values in {label}"),
                format!("{}", out.len()),
            ));
        }
        Ok(out)
    }

    fn appended(&self, node: roxmltree::Node, label: &str, expected: usize) -> Result<Vec<u8>> {
        let Some(app) = &self.appended else {
            return Err(self.error(format!("<AppendedData> for {label}"), "none in the file"));
        };
        let offset: usize = node
            .attribute("offset")
            .and_then(|s| s.trim().parse().ok())
            .filter(|&o| o <= app.bytes.len())
            .ok_or_else(|| {
                self.error(
                    format!(
                        "an offset inside the {} bytes of appended data for {label}",
                        app.bytes.len()
                    ),
                    format!("{:?}", node.attribute("offset")),
                )
            })?;
        if !app.base64 {
            return self.block(&app.bytes[offset..], label, expected);
        }
        // Base64: the array's text runs to the next array's offset.
        let doc = self.document("a VTK XML file")?;
        let next = doc
            .descendants()
            .filter(|n| n.has_tag_name("DataArray") && n.attribute("format") == Some("appended"))
            .filter_map(|n| n.attribute("offset")?.trim().parse::<usize>().ok())
            .filter(|&o| o > offset && o <= app.bytes.len())
            .min()
            .unwrap_or(app.bytes.len());
        let decoded = binary::base64_streams(&app.bytes[offset..next])
            .map_err(|f| self.error(format!("base64 appended data for {label}"), f))?;
        self.block(&decoded, label, expected)
    }
}

/// Bytes per value of a VTK type name.
pub fn scalar_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

/// Values of type `ty` (checked by [`scalar_size`]) as f64.
fn convert(bytes: &[u8], ty: &str, big: bool) -> Vec<f64> {
    macro_rules! each {
        ($t:ty) => {
            bytes
                .chunks_exact(std::mem::size_of::<$t>())
                .map(|c| {
                    let a = c.try_into().expect("chunk of the type's size");
                    (if big {
                        <$t>::from_be_bytes(a)
                    } else {
                        <$t>::from_le_bytes(a)
                    }) as f64
                })
                .collect()
        };
    }
    match ty {
        "Int8" => each!(i8),
        "UInt8" => each!(u8),
        "Int16" => each!(i16),
        "UInt16" => each!(u16),
        "Int32" => each!(i32),
        "UInt32" => each!(u32),
        "Float32" => each!(f32),
        "Int64" => each!(i64),
        "UInt64" => each!(u64),
        _ => each!(f64),
    }
}
