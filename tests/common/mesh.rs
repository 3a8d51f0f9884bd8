//! Mesh files written by the tests: binary STL of triangles, and boxes as triangles.

/// The twelve triangles of the box of centre `c` and half sizes `h`, facing out.
pub fn box_triangles(c: [f64; 3], h: [f64; 3]) -> Vec<[[f32; 3]; 3]> {
    const FACES: [[usize; 3]; 12] = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    // Vertex i has x from bit 4, y from bit 2, z from bit 1.
    let v = |i: usize| {
        let s = |bit: usize, k: usize| {
            (if i & bit == 0 {
                c[k] - h[k]
            } else {
                c[k] + h[k]
            }) as f32
        };
        [s(4, 0), s(2, 1), s(1, 2)]
    };
    FACES.iter().map(|f| f.map(v)).collect()
}

/// A binary STL of `triangles` whose header declares `declared` of them.
pub fn binary_stl_declaring(triangles: &[[[f32; 3]; 3]], declared: u32) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out.extend(declared.to_le_bytes());
    for t in triangles {
        out.extend([0u8; 12]);
        t.iter().flatten().for_each(|x| out.extend(x.to_le_bytes()));
        out.extend([0u8; 2]);
    }
    out
}

/// A binary STL of `triangles`.
pub fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    binary_stl_declaring(triangles, triangles.len() as u32)
}
