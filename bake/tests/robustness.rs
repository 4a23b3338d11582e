//! Corrupted inputs never panic: byte mutations of a valid .glb and of the MediaPipe .obj either
//! bake or fail with an error naming the file.

mod common;

use common::*;
use visema_bake::{BakeOptions, MeshFormat, load_mesh_bytes};

fn try_bake(bytes: &[u8], format: MeshFormat, name: &str) {
    match load_mesh_bytes(bytes, format, name, None) {
        Ok(src) => {
            if let Err(e) = visema_bake::bake(&src, &BakeOptions::default()) {
                assert!(e.to_string().starts_with(name), "{e}");
            }
        }
        Err(e) => assert!(e.to_string().starts_with(name), "{e}"),
    }
}

#[test]
fn mutated_glb_never_panics() {
    let (v, f) = mediapipe();
    let m = scaled(&v, 0.01);
    let good = glb(&[("Face", m, f)], [0.0; 3], 1.0);
    let mut rng = Lcg(7);
    for _ in 0..500 {
        let mut b = good.clone();
        for _ in 0..1 + rng.next() % 4 {
            // Mostly the JSON chunk (structure), sometimes the binary data.
            let k = if rng.next().is_multiple_of(3) {
                (rng.next() as usize) % b.len()
            } else {
                20 + (rng.next() as usize) % 1200.min(b.len() - 20)
            };
            b[k] = (rng.next() & 0xff) as u8;
        }
        if rng.next().is_multiple_of(5) {
            let cut = (rng.next() as usize) % b.len();
            b.truncate(cut);
        }
        try_bake(&b, MeshFormat::Glb, "m.glb");
    }
}

#[test]
fn mutated_obj_never_panics() {
    let good = std::fs::read(mediapipe_obj()).unwrap();
    let mut rng = Lcg(11);
    let alphabet = b"0123456789 .-/\nvfe+naix";
    for _ in 0..500 {
        let mut b = good.clone();
        for _ in 0..1 + rng.next() % 6 {
            let k = (rng.next() as usize) % b.len();
            b[k] = alphabet[(rng.next() as usize) % alphabet.len()];
        }
        try_bake(&b, MeshFormat::Obj, "m.obj");
    }
}
