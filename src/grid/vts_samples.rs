//! Small VTK XML structured grids (.vts) written by hand, in the three
//! encodings ParaView writes: ASCII, inline binary (base64 of a UInt32 byte
//! count and the values) and appended raw data. They are the `.vts` seeds of
//! the fuzzer (`harness::fuzz`) and the hand-written samples of
//! tests/readers_vts.rs. `grid::vts` reads them with its own parser, so this
//! writer shares no code with the reader it feeds.
//!
//! Each encoding uses other value types on purpose (Float32 scalars and
//! Float64 points in ASCII and appended data, the other way round inline),
//! so that one grid exercises both precisions of both arrays.

/// The VTKFile document around `body` (a `<Piece>`'s contents) for a grid of
/// `dims` nodes; `appended` goes after the `<StructuredGrid>` element.
pub fn document(dims: [usize; 3], body: &str, appended: &str) -> String {
    let [x, y, z] = dims.map(|d| d.saturating_sub(1));
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt32\">\n\
         <StructuredGrid WholeExtent=\"0 {x} 0 {y} 0 {z}\">\n<Piece Extent=\"0 {x} 0 {y} 0 {z}\">\n\
         {body}</Piece>\n</StructuredGrid>\n{appended}</VTKFile>\n"
    )
}

/// VTK's inline binary block: base64 of a UInt32 byte count followed by the bytes.
pub fn base64_block(bytes: &[u8]) -> String {
    let mut all = (bytes.len() as u32).to_le_bytes().to_vec();
    all.extend_from_slice(bytes);
    base64::encode(all)
}

/// The grid (`dims` nodes, `points` and point scalar "T" in VTK's order,
/// x fastest) with both arrays as ASCII text.
pub fn ascii(dims: [usize; 3], points: &[[f64; 3]], scalars: &[f32]) -> Vec<u8> {
    let pts: Vec<String> = points.iter().flatten().map(|v| v.to_string()).collect();
    let vals: Vec<String> = scalars.iter().map(|v| v.to_string()).collect();
    let body = format!(
        "<PointData Scalars=\"T\">\n<DataArray type=\"Float32\" Name=\"T\" format=\"ascii\">{}</DataArray>\n</PointData>\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{}</DataArray>\n</Points>\n",
        vals.join(" "),
        pts.join(" ")
    );
    document(dims, &body, "").into_bytes()
}

/// The grid with both arrays inline binary: Float64 scalars, Float32 points.
pub fn binary(dims: [usize; 3], points: &[[f64; 3]], scalars: &[f32]) -> Vec<u8> {
    let pts: Vec<u8> = points
        .iter()
        .flatten()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect();
    let vals: Vec<u8> = scalars
        .iter()
        .flat_map(|&v| (v as f64).to_le_bytes())
        .collect();
    let body = format!(
        "<PointData>\n<DataArray type=\"Float64\" Name=\"T\" format=\"binary\">{}</DataArray>\n</PointData>\n\
         <Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"binary\">{}</DataArray>\n</Points>\n",
        base64_block(&vals),
        base64_block(&pts)
    );
    document(dims, &body, "").into_bytes()
}

/// The grid with both arrays in one raw `<AppendedData>` block (ParaView's
/// default): Float32 scalars, Float64 points, each a UInt32 byte count and
/// the values, at the offsets the `<DataArray>`s give.
pub fn appended_raw(dims: [usize; 3], points: &[[f64; 3]], scalars: &[f32]) -> Vec<u8> {
    let pts: Vec<u8> = points
        .iter()
        .flatten()
        .flat_map(|&v| v.to_le_bytes())
        .collect();
    let vals: Vec<u8> = scalars.iter().flat_map(|&v| v.to_le_bytes()).collect();
    let mut appended = Vec::new();
    let mut offsets = Vec::new();
    for block in [&vals, &pts] {
        offsets.push(appended.len());
        appended.extend_from_slice(&(block.len() as u32).to_le_bytes());
        appended.extend_from_slice(block);
    }
    let body = format!(
        "<PointData>\n<DataArray type=\"Float32\" Name=\"T\" format=\"appended\" offset=\"{}\"/>\n</PointData>\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>\n</Points>\n",
        offsets[0], offsets[1]
    );
    let marker = "@@APPENDED@@";
    let text = document(dims, &body, marker);
    let (before, after) = text
        .split_once(marker)
        .expect("document() places the appended text");
    let mut bytes = before.as_bytes().to_vec();
    bytes.extend_from_slice(b"<AppendedData encoding=\"raw\">\n_");
    bytes.extend_from_slice(&appended);
    bytes.extend_from_slice(b"\n</AppendedData>\n");
    bytes.extend_from_slice(after.as_bytes());
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648's test vectors, behind the four-byte count of VTK's block.
    #[test]
    fn base64_block_is_the_count_then_the_bytes() {
        assert_eq!(base64_block(b""), "AAAAAA==");
        assert_eq!(base64_block(b"f"), "AQAAAGY=");
        assert_eq!(base64_block(b"foobar"), "BgAAAGZvb2Jhcg==");
    }
}
