//! Tiny S3O models: one box-shaped piece per unit. Headless Spring still loads a model for every
//! unit (a unit without one is dropped), and collision volumes default to the model's extent.

/// An S3O file with a single piece named "base": a box `width` × `height` × `depth` elmos, standing on
/// the ground plane and centred on the origin.
pub fn box_model(width: f32, height: f32, depth: f32) -> Vec<u8> {
    let (hx, hz) = (width / 2.0, depth / 2.0);
    // Four corners per face, each face with its own normal.
    let faces: [([f32; 3], [[f32; 3]; 4]); 6] = [
        (
            [0.0, 1.0, 0.0],
            [
                [-hx, height, -hz],
                [hx, height, -hz],
                [hx, height, hz],
                [-hx, height, hz],
            ],
        ),
        (
            [0.0, -1.0, 0.0],
            [
                [-hx, 0.0, hz],
                [hx, 0.0, hz],
                [hx, 0.0, -hz],
                [-hx, 0.0, -hz],
            ],
        ),
        (
            [1.0, 0.0, 0.0],
            [
                [hx, 0.0, -hz],
                [hx, 0.0, hz],
                [hx, height, hz],
                [hx, height, -hz],
            ],
        ),
        (
            [-1.0, 0.0, 0.0],
            [
                [-hx, 0.0, hz],
                [-hx, 0.0, -hz],
                [-hx, height, -hz],
                [-hx, height, hz],
            ],
        ),
        (
            [0.0, 0.0, 1.0],
            [
                [hx, 0.0, hz],
                [-hx, 0.0, hz],
                [-hx, height, hz],
                [hx, height, hz],
            ],
        ),
        (
            [0.0, 0.0, -1.0],
            [
                [-hx, 0.0, -hz],
                [hx, 0.0, -hz],
                [hx, height, -hz],
                [-hx, height, -hz],
            ],
        ),
    ];
    let uv = [[0.0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

    const HEADER: usize = 52;
    const PIECE: usize = 52;
    let texture1 = b"tex1.png\0";
    let texture2 = b"tex2.png\0";
    let name = b"base\0";
    let texture1_at = HEADER;
    let texture2_at = texture1_at + texture1.len();
    let piece_at = texture2_at + texture2.len();
    let name_at = piece_at + PIECE;
    let vertices_at = name_at + name.len();
    let vertex_count = faces.len() * 4;
    let indices_at = vertices_at + vertex_count * 32;
    let index_count = faces.len() * 6;

    let mut out = Vec::with_capacity(indices_at + index_count * 4);
    let radius = (hx * hx + hz * hz + (height / 2.0) * (height / 2.0)).sqrt();
    out.extend_from_slice(b"Spring unit\0");
    push_i32(&mut out, 0);
    for v in [radius, height, 0.0, height / 2.0, 0.0] {
        push_f32(&mut out, v);
    }
    for v in [piece_at, 0, texture1_at, texture2_at] {
        push_i32(&mut out, v as i32);
    }
    out.extend_from_slice(texture1);
    out.extend_from_slice(texture2);
    let piece = [
        name_at,
        0, // children
        0,
        vertex_count,
        vertices_at,
        0, // vertex type
        0, // triangles
        index_count,
        indices_at,
        0, // collision data
    ];
    for v in piece {
        push_i32(&mut out, v as i32);
    }
    for _ in 0..3 {
        push_f32(&mut out, 0.0);
    }
    out.extend_from_slice(name);
    for (normal, corners) in &faces {
        for (corner, tex) in corners.iter().zip(uv) {
            for v in corner.iter().chain(normal.iter()).chain(tex.iter()) {
                push_f32(&mut out, *v);
            }
        }
    }
    for face in 0..faces.len() as i32 {
        for i in [0, 1, 2, 0, 2, 3] {
            push_i32(&mut out, face * 4 + i);
        }
    }
    debug_assert_eq!(out.len(), indices_at + index_count * 4);
    out
}

fn push_i32(out: &mut Vec<u8>, v: i32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn push_f32(out: &mut Vec<u8>, v: f32) {
    out.extend_from_slice(&v.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i32_at(b: &[u8], at: usize) -> i32 {
        i32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    #[test]
    fn box_model_offsets_point_inside_the_file() {
        let m = box_model(20.0, 10.0, 30.0);
        assert_eq!(&m[..12], b"Spring unit\0");
        let root = i32_at(&m, 36) as usize;
        let name = i32_at(&m, root) as usize;
        assert_eq!(&m[name..name + 5], b"base\0");
        let vertices = i32_at(&m, root + 12);
        assert_eq!(vertices, 24);
        let index_table = i32_at(&m, root + 32) as usize;
        let index_count = i32_at(&m, root + 28) as usize;
        assert_eq!(index_table + index_count * 4, m.len());
        for i in 0..index_count {
            assert!(i32_at(&m, index_table + 4 * i) < 24);
        }
    }
}
