//! The seed files of the VTK kinds, as VTK and ParaView wrote them
//! (tests/data/): included in the binary, so the fuzzer needs no files.

/// Seeds written by VTK 9.7 (scripts/write_vts_samples.py): every codec in
/// every block placement, both header types and byte orders.
pub(super) const VTK_WRITTEN_VTS: [(&str, &[u8]); 8] = [
    (
        "raw_zlib_u64_le.vts",
        include_bytes!("../../../tests/data/vts/raw_zlib_u64_le.vts"),
    ),
    (
        "raw_lz4_u64_be.vts",
        include_bytes!("../../../tests/data/vts/raw_lz4_u64_be.vts"),
    ),
    (
        "raw_lzma_u64_le.vts",
        include_bytes!("../../../tests/data/vts/raw_lzma_u64_le.vts"),
    ),
    (
        "raw_none_u64_be.vts",
        include_bytes!("../../../tests/data/vts/raw_none_u64_be.vts"),
    ),
    (
        "binary_zlib_u32_be_f32.vts",
        include_bytes!("../../../tests/data/vts/binary_zlib_u32_be_f32.vts"),
    ),
    (
        "binary_lzma_u64_be.vts",
        include_bytes!("../../../tests/data/vts/binary_lzma_u64_be.vts"),
    ),
    (
        "b64_lz4_u64_le.vts",
        include_bytes!("../../../tests/data/vts/b64_lz4_u64_le.vts"),
    ),
    (
        "b64_lzma_u32_le.vts",
        include_bytes!("../../../tests/data/vts/b64_lzma_u32_le.vts"),
    ),
];

pub(super) const VTK_LEGACY: [&[u8]; 4] = [
    include_bytes!("../../../tests/data/vtk/ascii_42.vtk"),
    include_bytes!("../../../tests/data/vtk/binary_51.vtk"),
    include_bytes!("../../../tests/data/vtk/ascii_42_scalars.vtk"),
    include_bytes!("../../../tests/data/vtk/binary_51_scalars.vtk"),
];

pub(super) const PVTS_FILE: &[u8] = include_bytes!("../../../tests/data/pvts/pieces.pvts");
pub(super) const PVTS_PIECES: [(&str, &[u8]); 3] = [
    (
        "pieces_0.vts",
        include_bytes!("../../../tests/data/pvts/pieces_0.vts"),
    ),
    (
        "pieces_1.vts",
        include_bytes!("../../../tests/data/pvts/pieces_1.vts"),
    ),
    (
        "pieces_2.vts",
        include_bytes!("../../../tests/data/pvts/pieces_2.vts"),
    ),
];
