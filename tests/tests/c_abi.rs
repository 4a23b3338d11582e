//! The C ABI of the runtime (`visema-wasm`, the surface a web or mobile app calls), on the host:
//! the same frames as the Rust player, bit for bit; errors as codes, never a crash.

use visema_player::{Player, Pose};
use visema_tests::{asset, phones_of, reference_bake, reference_pack};
use visema_wasm::*;

fn load(bytes: &[u8], lang: &str) -> (*mut Visema, i32) {
    let mut err = 99;
    // SAFETY: valid slices and a writable error slot.
    let h = unsafe {
        visema_load(
            bytes.as_ptr(),
            bytes.len(),
            lang.as_ptr(),
            lang.len(),
            &mut err,
        )
    };
    (h, err)
}

fn push(h: *mut Visema, phone: &str, a: f64, b: f64) -> i32 {
    // SAFETY: a live handle and a valid slice.
    unsafe { visema_push(h, phone.as_ptr(), phone.len(), a, b) }
}

#[test]
fn frames_match_the_player_bit_for_bit() {
    let bytes = &reference_bake().bytes;
    let (h, err) = load(bytes, "");
    assert_eq!(err, VISEMA_OK);
    assert!(!h.is_null());
    let phones = phones_of(&asset("utterances/ptbr-bomdia.TextGrid"));
    let player = Player::from_pack(reference_pack()).expect("player");
    let stream = player
        .batch(phones.iter().copied(), Default::default())
        .expect("phones");
    // SAFETY (whole block): `h` is live until visema_destroy; buffer lengths from the handle.
    unsafe {
        let n = visema_vertex_count(h) as usize;
        assert_eq!(n, player.rest_positions().len());
        assert_eq!(
            visema_index_count(h) as usize,
            reference_pack().mesh.indices.len()
        );
        // Streaming: before the phones arrive the pose is not decided yet.
        assert_eq!(visema_pose_at(h, 0.5), VISEMA_NOT_YET);
        assert!(visema_needs_until(h) > 0.0);
        for &(p, a, b) in &phones {
            assert_eq!(push(h, p, a, b), VISEMA_OK, "{p}");
        }
        visema_finish(h);
        let (mut pos, mut nrm) = (
            player.rest_positions().to_vec(),
            player.rest_normals().to_vec(),
        );
        let mut moved = false;
        for k in 0..60 {
            let t = k as f64 / 25.0;
            assert_eq!(visema_pose_at(h, t), VISEMA_OK);
            assert_eq!(visema_deform(h), VISEMA_OK);
            let pose = stream.pose_at(t).unwrap_or(Pose::REST);
            player.deform(&pose, &mut pos, &mut nrm).expect("deform");
            let f = std::slice::from_raw_parts(visema_pose(h), VISEMA_POSE_FLOATS);
            assert_eq!(f[0], pose.jaw_deg);
            assert_eq!(&f[3..6], &pose.upper);
            let p = std::slice::from_raw_parts(visema_positions(h), 3 * n);
            let q = std::slice::from_raw_parts(visema_normals(h), 3 * n);
            assert!(p == pos.as_flattened(), "positions differ at frame {k}");
            assert!(q == nrm.as_flattened(), "normals differ at frame {k}");
            moved |= pos != player.rest_positions();
        }
        assert!(moved, "the mouth never moved");
        // A new utterance on the same handle starts from rest.
        visema_reset(h);
        assert_eq!(push(h, "a", 0.0, 0.3), VISEMA_OK);
        visema_finish(h);
        assert_eq!(visema_pose_at(h, 10.0), VISEMA_OK);
        assert_eq!(visema_deform(h), VISEMA_OK);
        let p = std::slice::from_raw_parts(visema_positions(h), 3 * n);
        assert!(
            p == player.rest_positions().as_flattened(),
            "rest after the tail"
        );
        visema_destroy(h);
    }
}

#[test]
fn bad_input_gives_error_codes() {
    let bytes = &reference_bake().bytes;
    // Not a pack; a truncated pack; a flipped byte.
    assert_eq!(
        load(b"not a pack", ""),
        (std::ptr::null_mut(), VISEMA_ERR_PACK)
    );
    assert_eq!(load(&bytes[..bytes.len() / 2], "").1, VISEMA_ERR_PACK);
    let mut bad = bytes.clone();
    let mid = bad.len() / 3;
    bad[mid] ^= 0x55;
    assert_eq!(load(&bad, "").1, VISEMA_ERR_PACK);
    assert_eq!(load(bytes, "xx-XX").1, VISEMA_ERR_LANGUAGE);
    assert_eq!(load(bytes, "\u{fffd}").1, VISEMA_ERR_LANGUAGE);
    // SAFETY: null pointers with lengths are refused, not read; invalid UTF-8 is a code.
    unsafe {
        let mut err = 0;
        assert!(visema_load(std::ptr::null(), 10, std::ptr::null(), 0, &mut err).is_null());
        assert_eq!(err, VISEMA_ERR_NULL);
        assert_eq!(visema_pose_at(std::ptr::null_mut(), 0.0), VISEMA_ERR_NULL);
        assert_eq!(visema_deform(std::ptr::null_mut()), VISEMA_ERR_NULL);
        assert_eq!(visema_vertex_count(std::ptr::null()), 0);
        assert!(visema_positions(std::ptr::null()).is_null());
        visema_finish(std::ptr::null_mut());
        visema_destroy(std::ptr::null_mut());
        let (h, err) = load(bytes, "pt-BR");
        assert_eq!(err, VISEMA_OK);
        assert_eq!(
            visema_push(h, [0xff, 0xfe].as_ptr(), 2, 0.0, 0.1),
            VISEMA_ERR_UTF8
        );
        assert_eq!(push(h, "a", 0.0, 0.2), VISEMA_OK);
        assert_eq!(push(h, "p", f64::NAN, 0.3), VISEMA_ERR_PHONE);
        assert_eq!(push(h, "p", 0.3, 0.2), VISEMA_ERR_PHONE);
        assert_eq!(push(h, "p", 0.1, 0.3), VISEMA_ERR_PHONE); // overlaps "a"
        visema_finish(h);
        assert_eq!(push(h, "p", 0.5, 0.6), VISEMA_ERR_PHONE);
        let mut len = 0;
        let m = visema_error_message(VISEMA_ERR_PHONE, &mut len);
        let text = std::str::from_utf8(std::slice::from_raw_parts(m, len)).expect("UTF-8");
        assert!(text.contains("in order"), "{text}");
        visema_destroy(h);
        // Scratch memory round trip.
        let p = visema_alloc(1000);
        assert!(!p.is_null());
        std::slice::from_raw_parts_mut(p, 1000).copy_from_slice(&[7; 1000]);
        visema_free(p, 1000);
        assert!(visema_alloc(0).is_null());
    }
}
