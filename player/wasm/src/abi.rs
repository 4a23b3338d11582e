//! The runtime's C functions (declared in `include/visema.h`, generated from this file). Each
//! one checks its pointers for null and forwards to [`Visema`].

use core::ptr::{null, null_mut};

use visema_formats::pack::SubMesh;
use visema_player::{Interp, WarningKind};

use crate::handle::LoadError;
use crate::*;

/// Number of floats [`visema_pose`] points to.
pub const VISEMA_POSE_FLOATS: usize = 24;
/// Floats per vertex of [`visema_rig_attributes`]: upper factor, lower factor, corner blend,
/// side, jaw weight.
pub const VISEMA_RIG_FLOATS: usize = 5;
/// Floats [`visema_head`] writes.
pub const VISEMA_HEAD_FLOATS: usize = 29;
/// Floats [`visema_mouth`] writes.
pub const VISEMA_MOUTH_FLOATS: usize = 4;

/// `VisemaOptions::flags`: use the options' language or table only when the pack carries no
/// table of its own (otherwise they replace the pack's).
pub const VISEMA_LOAD_IF_PACK_HAS_NONE: u32 = 1;
/// `VisemaOptions::flags`: phones the table does not know, and labels the alphabet does not
/// know, are errors (`VISEMA_ERR_PHONE`) instead of warnings.
pub const VISEMA_LOAD_STRICT: u32 = 2;
/// `VisemaOptions::flags`: the paper's cubic Hermite trajectories (eq. 9) instead of the
/// critically damped ones.
pub const VISEMA_LOAD_HERMITE: u32 = 4;

/// A phone the language table does not know: it is skipped (transparent to the context).
pub const VISEMA_WARNING_UNKNOWN_PHONE: i32 = 1;
/// A phone of zero duration: ignored.
pub const VISEMA_WARNING_ZERO_DURATION: i32 = 2;
/// A label the alphabet does not know ([`visema_push_label`]): played as a pause.
pub const VISEMA_WARNING_UNKNOWN_LABEL: i32 = 3;

/// How [`visema_open`] loads a pack. All fields may be zero (null pointers with length 0).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VisemaOptions {
    /// A built-in language table's tag (`pt-BR`, `en-US`), UTF-8, or null.
    pub language: *const u8,
    /// Length of `language`, bytes.
    pub language_len: usize,
    /// A language table's bytes (the binary form; native builds also read TOML text), or null.
    /// Takes precedence over `language`.
    pub table: *const u8,
    /// Length of `table`, bytes.
    pub table_len: usize,
    /// `VISEMA_LOAD_*` flags, or-ed.
    pub flags: u32,
}

/// A warning about the phones pushed since the last reset (see [`visema_warning`]).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VisemaWarning {
    /// `VISEMA_WARNING_*`.
    pub kind: i32,
    /// Position of the phone among the pushed phones.
    pub phone_index: u32,
    /// Its start, s.
    pub start_s: f64,
    /// The label concerned (UTF-8, not NUL-terminated; null when none). Valid until the next
    /// push, reset or destroy.
    pub label: *const u8,
    /// Length of `label`, bytes.
    pub label_len: usize,
}

/// What is being said at a time (see [`visema_segment_at`]).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VisemaSegment {
    /// Position of the phone among the pushed phones; -1 for a silence made of gaps.
    pub phone_index: i32,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// The phone (`_` for silence), UTF-8, not NUL-terminated. Valid until the next push,
    /// reset or destroy.
    pub phone: *const u8,
    /// Length of `phone`, bytes.
    pub phone_len: usize,
    /// The viseme (`rest` for silence); null while undecided or for a phone the table does
    /// not know.
    pub viseme: *const u8,
    /// Length of `viseme`, bytes.
    pub viseme_len: usize,
}

/// A contiguous part of the mesh (see [`visema_submesh`]).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VisemaSubmesh {
    /// First vertex.
    pub first_vertex: u32,
    /// Number of vertices.
    pub vertex_count: u32,
    /// First entry of the index list.
    pub first_index: u32,
    /// Number of indices (3 per triangle).
    pub index_count: u32,
    /// The role's code in the pack (SPEC.md: 0 skin, 1 upper teeth, 2 lower teeth, 3 tongue,
    /// 4 eyes, 5 other; later versions add more).
    pub role: u32,
    /// The role's name (`skin`, `upper-teeth`, ...), UTF-8, not NUL-terminated, static.
    pub role_name: *const u8,
    /// Length of `role_name`, bytes.
    pub role_name_len: usize,
    /// The sub-mesh's name from the source file, UTF-8, not NUL-terminated; valid for the
    /// handle's life.
    pub name: *const u8,
    /// Length of `name`, bytes.
    pub name_len: usize,
}

/// Loads a head pack: the handle, or null with the detail in `*error` (if not null; a bad
/// pack's section and byte offset among it). `options` may be null: the pack's own language
/// table (pt-BR when it carries none), lenient, damped trajectories. The pack bytes are not
/// kept: free them afterwards.
///
/// # Safety
/// `pack` valid for `len` bytes; `options` null or valid, with its pointers valid for their
/// lengths; `error` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_open(
    pack: *const u8,
    len: usize,
    options: *const VisemaOptions,
    error: *mut VisemaErrorInfo,
) -> *mut Visema {
    // SAFETY: the caller's contract.
    let r = unsafe { open(pack, len, options) };
    let (h, info) = match r {
        Ok(v) => (Box::into_raw(Box::new(v)), VisemaErrorInfo::new(VISEMA_OK)),
        Err(LoadError(info)) => (null_mut(), *info),
    };
    // SAFETY: the caller's contract.
    unsafe { info.store(error) };
    h
}

/// # Safety
/// As [`visema_open`].
unsafe fn open(
    pack: *const u8,
    len: usize,
    options: *const VisemaOptions,
) -> Result<Visema, LoadError> {
    let err = |code| LoadError(Box::new(VisemaErrorInfo::new(code)));
    // SAFETY: the caller's contract.
    let pack = unsafe { bytes(pack, len) }.ok_or(err(VISEMA_ERR_NULL))?;
    // SAFETY: the caller's contract.
    let o = match unsafe { options.as_ref() } {
        None => LoadOptions::default(),
        Some(o) => {
            if o.flags & !(VISEMA_LOAD_IF_PACK_HAS_NONE | VISEMA_LOAD_STRICT | VISEMA_LOAD_HERMITE)
                != 0
            {
                return Err(err(VISEMA_ERR_ARGUMENT));
            }
            LoadOptions {
                // SAFETY: the caller's contract.
                language: unsafe { text(o.language, o.language_len) }.map_err(err)?,
                // SAFETY: the caller's contract.
                table: unsafe { bytes(o.table, o.table_len) }.ok_or(err(VISEMA_ERR_NULL))?,
                if_pack_has_none: o.flags & VISEMA_LOAD_IF_PACK_HAS_NONE != 0,
                strict: o.flags & VISEMA_LOAD_STRICT != 0,
                interp: if o.flags & VISEMA_LOAD_HERMITE != 0 {
                    Interp::Hermite
                } else {
                    Interp::Damped
                },
            }
        }
    };
    Visema::new(pack, &o)
}

/// Loads a head pack (the first API; [`visema_open`] gives the error's detail). `lang`
/// (UTF-8, may be empty) picks a built-in table; empty uses the pack's own table (pt-BR if it
/// has none). Returns the handle, or null with the code in `*error` (if `error` is not null).
///
/// # Safety
/// `pack` valid for `len` bytes, `lang` for `lang_len` bytes, `error` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_load(
    pack: *const u8,
    len: usize,
    lang: *const u8,
    lang_len: usize,
    error: *mut i32,
) -> *mut Visema {
    let options = VisemaOptions {
        language: lang,
        language_len: lang_len,
        table: null(),
        table_len: 0,
        flags: 0,
    };
    let mut info = VisemaErrorInfo::new(VISEMA_OK);
    // SAFETY: the caller's contract; `options` and `info` are locals.
    let h = unsafe { visema_open(pack, len, &options, &mut info) };
    if !error.is_null() {
        // SAFETY: the caller's contract.
        unsafe { *error = info.code };
    }
    h
}

/// Frees a handle (null is ignored).
///
/// # Safety
/// `h` null or a handle from [`visema_open`] or [`visema_load`] not destroyed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_destroy(h: *mut Visema) {
    if !h.is_null() {
        // SAFETY: the caller's contract.
        drop(unsafe { Box::from_raw(h) });
    }
}

/// Pushes one phone (UTF-8 canonical IPA; `_` or empty = pause) spanning `[start_s, end_s]`.
/// A refused phone leaves the stream unchanged.
///
/// # Safety
/// `h` a live handle or null; `phone` valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_push(
    h: *mut Visema,
    phone: *const u8,
    len: usize,
    start_s: f64,
    end_s: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    let Some(v) = (unsafe { h.as_mut() }) else {
        return VISEMA_ERR_NULL;
    };
    // SAFETY: the caller's contract.
    match unsafe { text(phone, len) } {
        Ok(p) => v.push(p, start_s, end_s),
        Err(code) => code,
    }
}

#[cfg(any(feature = "readers", not(target_arch = "wasm32")))]
/// Pushes one phone label written in `alphabet` (`VISEMA_ALPHABET_*`: IPA, X-SAMPA, espeak,
/// ARPAbet; pauses such as `_`, `sil`, `sp` in any) spanning `[start_s, end_s]`: the phones it
/// stands for, the span split equally among them as the transcription readers do. A label the
/// alphabet does not know is played as a pause with a `VISEMA_WARNING_UNKNOWN_LABEL` (an error
/// with `VISEMA_LOAD_STRICT`). On an error nothing is pushed.
///
/// # Safety
/// `h` a live handle or null; `label` valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_push_label(
    h: *mut Visema,
    label: *const u8,
    len: usize,
    alphabet: i32,
    start_s: f64,
    end_s: f64,
) -> i32 {
    // SAFETY: the caller's contract.
    let Some(v) = (unsafe { h.as_mut() }) else {
        return VISEMA_ERR_NULL;
    };
    let Some(Some(a)) = alphabet_of(alphabet) else {
        return VISEMA_ERR_ARGUMENT;
    };
    // SAFETY: the caller's contract.
    match unsafe { text(label, len) } {
        Ok(l) => v.push_label(l, a, start_s, end_s),
        Err(code) => code,
    }
}

/// No more phones in this utterance: the tail eases to rest.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_finish(h: *mut Visema) {
    // SAFETY: the caller's contract.
    if let Some(v) = unsafe { h.as_mut() } {
        v.finish();
    }
}

/// A new, empty stream on the same head (the next utterance); the warnings are cleared.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_reset(h: *mut Visema) {
    // SAFETY: the caller's contract.
    if let Some(v) = unsafe { h.as_mut() } {
        v.reset();
    }
}

/// Computes the pose at `t_s` seconds and keeps it for [`visema_pose`] and [`visema_deform`]:
/// `VISEMA_OK`, or `VISEMA_NOT_YET` (the kept pose is unchanged). No allocation.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_pose_at(h: *mut Visema, t_s: f64) -> i32 {
    // SAFETY: the caller's contract.
    match unsafe { h.as_mut() } {
        Some(v) => v.pose_at(t_s),
        None => VISEMA_ERR_NULL,
    }
}

/// After `VISEMA_NOT_YET`: push phones until this time (s) before asking again.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_needs_until(h: *const Visema) -> f64 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(f64::NAN, |v| v.needs_until_s())
}

/// The kept pose: `VISEMA_POSE_FLOATS` floats (`jaw_deg, jaw_ty_mm, jaw_tz_mm, upper[3],
/// lower[3], corner[3]`, then P1..P4; head frame, mm). Valid until the next call on the
/// handle.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_pose(h: *const Visema) -> *const f32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(null(), |v| v.pose_floats().as_ptr())
}

/// The aperture of the kept pose, mm: the signed vertical opening between the lip-pair
/// vertices (negative: the lips pass through each other). NaN for a null handle.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_aperture(h: *const Visema) -> f32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(f32::NAN, |v| v.aperture_mm())
}

/// Deforms the mesh for the kept pose into the position and normal buffers: every vertex of
/// [`visema_rig_range`] is rewritten from rest, the others are never touched. No allocation.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_deform(h: *mut Visema) -> i32 {
    // SAFETY: the caller's contract.
    match unsafe { h.as_mut() } {
        Some(v) => v.deform(),
        None => VISEMA_ERR_NULL,
    }
}

/// The position buffer: `3 * visema_vertex_count` floats, mesh frame. The pointer stays
/// valid for the handle's life.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_positions(h: *const Visema) -> *const f32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(null(), |v| v.positions().as_ptr().cast())
}

/// The normal buffer: `3 * visema_vertex_count` floats, mesh frame, unit length.
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_normals(h: *const Visema) -> *const f32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(null(), |v| v.normals().as_ptr().cast())
}

/// Number of vertices (0 for null).
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_vertex_count(h: *const Visema) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(0, |v| v.positions().len() as u32)
}

/// The triangle list (3 indices per triangle).
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_indices(h: *const Visema) -> *const u32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(null(), |v| v.indices().as_ptr())
}

/// Number of indices (0 for null).
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_index_count(h: *const Visema) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(0, |v| v.indices().len() as u32)
}

#[cfg(any(feature = "readers", not(target_arch = "wasm32")))]
/// Mouth measures on the deformed buffers, `VISEMA_MOUTH_FLOATS` floats in mm: the aperture at
/// the lip pair, its smallest value along the mouth line (negative if the lips pass through
/// each other anywhere), the distance between the mouth corners, and the lip protrusion (head
/// frame, forward). The same numbers as the columns of `visema-play trace`.
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for `VISEMA_MOUTH_FLOATS` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_mouth(h: *const Visema, out: *mut f32) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    match v.mouth() {
        Some(m) => {
            // SAFETY: the caller's contract.
            unsafe { core::ptr::copy_nonoverlapping(m.as_ptr(), out, m.len()) };
            VISEMA_OK
        }
        None => VISEMA_ERR_RIG,
    }
}

/// The phone and viseme at `t_s` into `*out`: `VISEMA_OK`, or `VISEMA_NONE` where no phone
/// was pushed.
///
/// # Safety
/// `h` a live handle or null; `out` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_segment_at(
    h: *const Visema,
    t_s: f64,
    out: *mut VisemaSegment,
) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    let Some(s) = v.stream().segment_at(t_s) else {
        return VISEMA_NONE;
    };
    let viseme = s.viseme.unwrap_or("");
    let seg = VisemaSegment {
        phone_index: s.phone_index.map_or(-1, |i| i as i32),
        start_s: s.start_s,
        end_s: s.end_s,
        phone: s.phone.as_ptr(),
        phone_len: s.phone.len(),
        viseme: if s.viseme.is_some() {
            viseme.as_ptr()
        } else {
            null()
        },
        viseme_len: viseme.len(),
    };
    // SAFETY: the caller's contract.
    unsafe { out.write(seg) };
    VISEMA_OK
}

/// Number of warnings since the last reset (0 for null).
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_warning_count(h: *const Visema) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(0, |v| {
        (v.stream().warnings().len() + v.label_warnings().len()) as u32
    })
}

/// Warning number `i` (in phone order) into `*out`: `VISEMA_OK`, or `VISEMA_NONE` when there is
/// no such warning.
///
/// # Safety
/// `h` a live handle or null; `out` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_warning(h: *const Visema, i: u32, out: *mut VisemaWarning) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    match warning_at(v, i as usize) {
        Some(w) => {
            // SAFETY: the caller's contract.
            unsafe { out.write(w) };
            VISEMA_OK
        }
        None => VISEMA_NONE,
    }
}

/// The body of the getters that copy a fixed-size array out of the handle:
/// [`VISEMA_ERR_NULL`] for a null handle or a null `out`, else `get`'s `N` values written to
/// `out` and [`VISEMA_OK`].
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for `N` values.
unsafe fn copy_out<T: Copy, const N: usize>(
    h: *const Visema,
    out: *mut T,
    get: impl FnOnce(&Visema) -> [T; N],
) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    let values = get(v);
    // SAFETY: the caller's contract: `out` is writable for `N` values.
    unsafe { core::ptr::copy_nonoverlapping(values.as_ptr(), out, N) };
    VISEMA_OK
}

/// Warning `i` of the stream's warnings and the label mapping's, merged in phone order (the
/// wasm32 runtime has no label mapping, so there the merge is only the stream's list).
fn warning_at(v: &Visema, i: usize) -> Option<VisemaWarning> {
    let stream = v.stream().warnings();
    let labels = v.label_warnings();
    let from_stream = |w: &visema_player::Warning| {
        let (kind, label) = match &w.kind {
            WarningKind::UnknownPhone(l) => (VISEMA_WARNING_UNKNOWN_PHONE, l.as_str()),
            WarningKind::ZeroDuration => (VISEMA_WARNING_ZERO_DURATION, ""),
        };
        warning(kind, w.index, w.start_s, label)
    };
    if labels.is_empty() {
        return stream.get(i).map(from_stream);
    }
    // Walk both lists in phone order (both are already in push order).
    let (mut a, mut b) = (0, 0);
    for _ in 0..i {
        match (stream.get(a), labels.get(b)) {
            (Some(x), Some(y)) if x.index <= y.index => a += 1,
            (_, Some(_)) => b += 1,
            (Some(_), None) => a += 1,
            (None, None) => return None,
        }
    }
    match (stream.get(a), labels.get(b)) {
        (Some(x), Some(y)) if x.index <= y.index => Some(from_stream(x)),
        (_, Some(y)) => Some(warning(
            VISEMA_WARNING_UNKNOWN_LABEL,
            y.index,
            y.start_s,
            &y.label,
        )),
        (Some(x), None) => Some(from_stream(x)),
        (None, None) => None,
    }
}

fn warning(kind: i32, index: usize, start_s: f64, label: &str) -> VisemaWarning {
    VisemaWarning {
        kind,
        phone_index: index as u32,
        start_s,
        label: if label.is_empty() {
            null()
        } else {
            label.as_ptr()
        },
        label_len: label.len(),
    }
}

/// The rig as vertex attributes for a GPU path: `VISEMA_RIG_FLOATS` floats per vertex (upper
/// factor, lower factor, corner blend, side, jaw weight; zeros where the rig does not move the
/// vertex) into `out`, which must hold exactly `VISEMA_RIG_FLOATS * visema_vertex_count`
/// floats (`len`; `VISEMA_ERR_SIZE` otherwise).
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for `len` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_rig_attributes(h: *const Visema, out: *mut f32, len: usize) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    // SAFETY: the caller's contract.
    v.rig_attributes(unsafe { core::slice::from_raw_parts_mut(out, len) })
}

/// The vertex range `[out[0], out[0] + out[1])` that [`visema_deform`] writes: every rig vertex
/// lies in it, and only it changes from frame to frame (what an app uploads per frame).
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for 2 integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_rig_range(h: *const Visema, out: *mut u32) -> i32 {
    // SAFETY: the caller's contract, which is `copy_out`'s.
    unsafe { copy_out(h, out, Visema::rig_range) }
}

/// The ranges of vertices that [`visema_deform`] can change from rest (every other vertex
/// keeps its rest value forever): what an app re-uploads per frame, fewer bytes than the
/// whole [`visema_rig_range`]. Writes up to `capacity` ranges into `out` as pairs `first,
/// count` (`2 * capacity` integers) and returns how many ranges there are (call with
/// `capacity` 0 and `out` null to size the buffer), in increasing order; runs of moving
/// vertices separated by at most `bridge` unmoved ones are merged into one range (fewer,
/// larger uploads; 0 gives the exact runs). [`VISEMA_ERR_NULL`] for a null handle, or a null
/// `out` with a non-zero `capacity`. Allocates while it runs: call it once, at load.
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for `2 * capacity` integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_changed_ranges(
    h: *const Visema,
    bridge: u32,
    out: *mut u32,
    capacity: u32,
) -> i32 {
    // SAFETY: the caller's contract.
    let Some(v) = (unsafe { h.as_ref() }) else {
        return VISEMA_ERR_NULL;
    };
    if out.is_null() && capacity > 0 {
        return VISEMA_ERR_NULL;
    }
    let ranges = v.changed_ranges(bridge);
    for (k, r) in ranges.iter().take(capacity as usize).enumerate() {
        // SAFETY: the caller's contract: `k < capacity`.
        unsafe {
            *out.add(2 * k) = r.start;
            *out.add(2 * k + 1) = r.end - r.start;
        }
    }
    i32::try_from(ranges.len()).unwrap_or(i32::MAX)
}

/// What a GPU path needs besides the attributes, `VISEMA_HEAD_FLOATS` floats: the head frame
/// (`rotation`, 9 floats row-major from mesh to head axes; `origin`, 3, mesh units;
/// `mm_per_unit`: `head = mm_per_unit * rotation * (mesh - origin)`), then P1, P2, P3, P4
/// and the TMJ centre (3 each, head frame, mm) and the mouth width (mm).
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for `VISEMA_HEAD_FLOATS` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_head(h: *const Visema, out: *mut f32) -> i32 {
    // SAFETY: the caller's contract, which is `copy_out`'s.
    unsafe { copy_out(h, out, Visema::head) }
}

/// The landmark vertices into `out[4]`: the lip pair (upper, lower; the aperture is measured
/// between them) and the mouth corners (left, right).
///
/// # Safety
/// `h` a live handle or null; `out` null or writable for 4 integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_landmark_vertices(h: *const Visema, out: *mut u32) -> i32 {
    // SAFETY: the caller's contract, which is `copy_out`'s.
    unsafe { copy_out(h, out, Visema::landmark_vertices) }
}

/// Number of sub-meshes (0 for null).
///
/// # Safety
/// `h` a live handle or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_submesh_count(h: *const Visema) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { h.as_ref() }.map_or(0, |v| v.submeshes().len() as u32)
}

/// Sub-mesh number `i` into `*out`: `VISEMA_OK`, or `VISEMA_NONE` past the last. Renderers
/// choose the material by its role (skin, teeth, tongue, eyes, the mouth's interior).
///
/// # Safety
/// `h` a live handle or null; `out` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_submesh(h: *const Visema, i: u32, out: *mut VisemaSubmesh) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(v), false) = (unsafe { h.as_ref() }, out.is_null()) else {
        return VISEMA_ERR_NULL;
    };
    let Some(s) = v.submeshes().get(i as usize) else {
        return VISEMA_NONE;
    };
    let SubMesh {
        name,
        role,
        first_vertex,
        vertex_count,
        first_index,
        index_count,
    } = s;
    let role_name = role.name();
    let sm = VisemaSubmesh {
        first_vertex: *first_vertex,
        vertex_count: *vertex_count,
        first_index: *first_index,
        index_count: *index_count,
        role: *role as u32,
        role_name: role_name.as_ptr(),
        role_name_len: role_name.len(),
        name: name.as_ptr(),
        name_len: name.len(),
    };
    // SAFETY: the caller's contract.
    unsafe { out.write(sm) };
    VISEMA_OK
}

/// The name of the language table in use (UTF-8, not NUL-terminated, valid for the handle's
/// life), its length in `*len` (if not null). Null for a null handle.
///
/// # Safety
/// `h` a live handle or null; `len` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn visema_language(h: *const Visema, len: *mut usize) -> *const u8 {
    // SAFETY: the caller's contract.
    let name = unsafe { h.as_ref() }.map_or("", |v| v.runtime().table().name.as_str());
    if !len.is_null() {
        // SAFETY: the caller's contract.
        unsafe { *len = name.len() };
    }
    if h.is_null() { null() } else { name.as_ptr() }
}
