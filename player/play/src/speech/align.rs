//! Forced alignment of a recording to a reference synthesis of its text (TTS + DTW).
//!
//! The reference is a [`Synthesis`]: audio with exact phoneme times. [`align`] finds where the
//! recording says what the reference says and carries every phoneme boundary over:
//!
//! 1. **Speech by energy.** Frame energies of the recording give its noise floor (5th
//!    percentile) and speech level (95th); frames above `floor + 0.3 (level - floor)` (at least
//!    6 dB above the floor) are speech, runs shorter than 30 ms are ignored. No speech at all,
//!    or less than 15 dB between floor and level, is [`AlignError::NoSpeech`]. The recording is
//!    cut to its speech plus [`PAD_S`] on each side; the reference gets [`PAD_S`] of silence at
//!    each end, so the two begin and end alike.
//! 2. **Features.** MFCCs with cepstral mean normalisation and deltas ([`super::features`]).
//! 3. **Warp.** [`super::dtw`]: first on a grid four times coarser (20 ms) in a band of a
//!    quarter of the length about the diagonal, then at full resolution in a band of ±80 ms
//!    about the coarse path. The slope is bounded to [1/2, 2] except inside silences of the
//!    recording and pauses of the reference, which may stretch freely.
//! 4. **Boundaries through the path.** Each reference frame maps to the mean recording time of
//!    the path cells in its row; a boundary between frames is interpolated linearly.
//! 5. **Refinement on acoustic change.** Each boundary moves to the strongest local spectral
//!    change (the distance between the mean features 20 ms before and after) within ±15 ms,
//!    weighted towards the warped position, when the reference itself changes there.
//! 6. **Silences by energy.** A silence of the recording of at least [`MIN_PAUSE_S`] at a word
//!    boundary becomes a pause; a reference pause that the speaker did not make disappears.
//! 7. **Confidence.** The recording is also warped (coarse grid, same band) onto a control: the
//!    reference cut into 200 ms chunks put in reverse order, the same sounds with natural local
//!    dynamics in the wrong order, what matching the wrong words costs on this recording. Over
//!    a word's recording frames, the ratio of the path's cost to the control's gives its
//!    confidence: 1 at a ratio of 0.75 or less, 0 at 0.95 or more, linear between. The
//!    utterance's confidence is the same over all frames; below [`MIN_CONFIDENCE`] (a ratio
//!    above 0.90) the alignment is refused ([`AlignError::Mismatch`]). On the bench's sets the
//!    right texts gave ratios up to 0.88 (real and Festival speech) and other sentences' texts
//!    0.92 and more.

use super::audio::Audio;
use super::dtw::{self, Band, Input};
use super::features::{self, DIMS, Features, HOP_S, WINDOW_S};
use super::{SynthPhoneme, Synthesis};

/// Silence added to each end of the reference, and kept about the recording's speech, s.
pub const PAD_S: f64 = 0.15;
/// Shortest silence at a word boundary that becomes a pause, s.
pub const MIN_PAUSE_S: f64 = 0.1;
/// Below this utterance confidence the alignment is refused.
pub const MIN_CONFIDENCE: f64 = 0.25;
/// The recording's speech may last at most this many times the reference's (and at least its
/// inverse) before the two are refused as different utterances.
pub const MAX_DURATION_RATIO: f64 = 3.0;
/// Coarse grid of the first pass, frames.
const COARSE: usize = 4;
/// Half-width of the fine band about the coarse path, frames (80 ms).
const FINE_RADIUS: usize = 16;
/// Search radius of the boundary refinement, frames (15 ms).
const REFINE_FRAMES: i64 = 3;

/// Why there is no alignment.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AlignError {
    /// The recording has no speech energy.
    #[error("no speech found (level {level_db:.0} dBFS, {range_db:.0} dB above the noise floor)")]
    NoSpeech {
        /// 95th percentile of the frame energies, dBFS.
        level_db: f64,
        /// Between the 5th and the 95th percentile, dB.
        range_db: f64,
    },
    /// The speech lasts far longer or shorter than the text takes to say.
    #[error(
        "the recording's speech lasts {recording_s:.1} s but the text takes about {reference_s:.1} s to say: they cannot be the same utterance"
    )]
    Duration {
        /// Speech in the recording, s.
        recording_s: f64,
        /// Speech in the reference, s.
        reference_s: f64,
    },
    /// The text has nothing to say.
    #[error("the text gives no phonemes to align")]
    NoPhonemes,
    /// The recording does not match the text.
    #[error(
        "the recording does not match the text (alignment confidence {confidence:.2}, below {min:.2}; {words_low} of {words} words unmatched)"
    )]
    Mismatch {
        /// Utterance confidence.
        confidence: f64,
        /// The threshold.
        min: f64,
        /// Words below 0.2.
        words_low: usize,
        /// Words.
        words: usize,
    },
    /// The recording is longer than one alignment handles.
    #[error(
        "{0:.0} s of audio is more than one alignment handles (at most {MAX_AUDIO_S:.0} s): split it at pauses"
    )]
    TooLong(f64),
}

/// The longest recording aligned in one piece, s.
pub const MAX_AUDIO_S: f64 = 600.0;

/// One aligned phoneme.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedPhoneme {
    /// The reference's mnemonic (`_` for a pause the recording has and the reference had not).
    pub mnemonic: String,
    /// Start, s (recording time).
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Word index, `None` for pauses.
    pub word: Option<usize>,
}

/// One aligned word.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedWord {
    /// The word as written.
    pub text: String,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// 0 (no better than chance) to 1 (every frame matched to one of its closest reference
    /// frames).
    pub confidence: f64,
}

/// The alignment of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// Phonemes covering `0..duration_s`, contiguous, pauses included.
    pub phonemes: Vec<AlignedPhoneme>,
    /// Words.
    pub words: Vec<AlignedWord>,
    /// Duration-weighted mean word confidence.
    pub confidence: f64,
    /// Mean local distance along the warp path.
    pub cost: f64,
    /// The recording's duration, s.
    pub duration_s: f64,
}

/// Options of [`align`] (the defaults are the documented method; the bench turns steps off to
/// measure them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignOptions {
    /// Step 5.
    pub refine: bool,
    /// Step 6.
    pub pauses: bool,
    /// Refuse below [`MIN_CONFIDENCE`].
    pub refuse: bool,
}

impl Default for AlignOptions {
    fn default() -> Self {
        AlignOptions {
            refine: true,
            pauses: true,
            refuse: true,
        }
    }
}

/// Speech frames of a recording by energy (step 1), or why there are none.
#[derive(Clone, Debug)]
pub struct Speech {
    /// Per frame: above the speech threshold.
    pub voiced: Vec<bool>,
    /// First speech frame.
    pub first: usize,
    /// One past the last speech frame.
    pub last: usize,
    /// The threshold, dBFS.
    pub threshold_db: f32,
}

impl Speech {
    /// The speech span, s.
    pub fn duration_s(&self) -> f64 {
        (self.last - self.first) as f64 * HOP_S
    }
}

/// The runs `start..end` of frames equal to `value`.
fn runs_of(flags: &[bool], value: bool) -> Vec<(usize, usize)> {
    let mut r = Vec::new();
    let mut k = 0;
    while k < flags.len() {
        if flags[k] == value {
            let s = k;
            while k < flags.len() && flags[k] == value {
                k += 1;
            }
            r.push((s, k));
        } else {
            k += 1;
        }
    }
    r
}

/// Finds the speech frames of `f` by energy.
pub fn detect_speech(f: &Features) -> Result<Speech, AlignError> {
    let floor = features::quantile(&f.energy_db, 0.05);
    let level = features::quantile(&f.energy_db, 0.95);
    let range = level - floor;
    if f.is_empty() || level < -60.0 || range < 15.0 {
        return Err(AlignError::NoSpeech {
            level_db: level as f64,
            range_db: range as f64,
        });
    }
    let threshold = floor + (0.3 * range).max(6.0);
    let mut voiced: Vec<bool> = f.energy_db.iter().map(|&e| e > threshold).collect();
    // Drop blips shorter than 30 ms.
    let min_run = (0.03 / HOP_S).round() as usize;
    for (s, e) in runs_of(&voiced, true) {
        if e - s < min_run {
            voiced[s..e].iter_mut().for_each(|v| *v = false);
        }
    }
    // Clicks and breaths before or after the utterance are not its speech: runs shorter than
    // 250 ms without 60 ms of loud frames (within 10 dB of the speech level: a vowel has them),
    // that end 300 ms or more before the first loud run (or start as long after the last one).
    let runs = runs_of(&voiced, true);
    let short = (0.25 / HOP_S) as usize;
    let gap = (0.3 / HOP_S) as usize;
    let loud = |&(s, e): &(usize, usize)| {
        f.energy_db[s..e]
            .iter()
            .filter(|&&x| x >= level - 10.0)
            .count() as f64
            * HOP_S
            >= 0.06
    };
    if let (Some(fl), Some(ll)) = (runs.iter().position(loud), runs.iter().rposition(loud)) {
        let (start, end) = (runs[fl].0, runs[ll].1);
        for &(s, e) in runs[..fl].iter().chain(&runs[ll + 1..]) {
            if e - s < short && (e + gap <= start || s >= end + gap) {
                voiced[s..e].iter_mut().for_each(|v| *v = false);
            }
        }
    }
    let first = voiced.iter().position(|&v| v);
    let last = voiced.iter().rposition(|&v| v);
    match (first, last) {
        (Some(a), Some(b)) => Ok(Speech {
            voiced,
            first: a,
            last: b + 1,
            threshold_db: threshold,
        }),
        _ => Err(AlignError::NoSpeech {
            level_db: level as f64,
            range_db: range as f64,
        }),
    }
}

/// The speech span of a synthesis from its phoneme events: first and last non-pause phoneme, s.
pub fn reference_speech(s: &Synthesis) -> Option<(f64, f64)> {
    let first = s
        .phonemes
        .iter()
        .find(|p| p.word.is_some() && p.end_s > p.start_s)?;
    let last = s
        .phonemes
        .iter()
        .rev()
        .find(|p| p.word.is_some() && p.end_s > p.start_s)?;
    Some((first.start_s, last.end_s))
}

/// Checks that the recording's speech could be the reference's text (step 1's duration check):
/// returns the ratio recording / reference.
pub fn duration_ratio(speech: &Speech, reference: &Synthesis) -> Result<f64, AlignError> {
    let (a, b) = reference_speech(reference).ok_or(AlignError::NoPhonemes)?;
    let r = speech.duration_s();
    let s = (b - a).max(1e-3);
    let ratio = r / s;
    if !(1.0 / MAX_DURATION_RATIO..=MAX_DURATION_RATIO).contains(&ratio) {
        return Err(AlignError::Duration {
            recording_s: r,
            reference_s: s,
        });
    }
    Ok(ratio)
}

/// Deterministic low-level noise, so that the reference's silences have a spectrum (about
/// −70 dBFS; log of zero energy would make every silence frame an outlier).
fn dither(n: usize, seed: u32) -> impl Iterator<Item = f32> {
    let mut x = seed.wrapping_mul(2_654_435_761).max(1);
    (0..n).map(move |_| {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x as f32 / u32::MAX as f32 - 0.5) * 6e-4
    })
}

/// The reference padded with [`PAD_S`] of dithered silence at each end, its phonemes shifted.
fn padded(reference: &Synthesis) -> (Audio, Vec<SynthPhoneme>) {
    let rate = reference.sample_rate;
    let pad = (PAD_S * rate as f64).round() as usize;
    let mut samples: Vec<f32> = dither(pad, 1).collect();
    let noise: Vec<f32> = dither(reference.samples.len(), 2).collect();
    samples.extend(
        reference
            .samples
            .iter()
            .zip(noise)
            .map(|(&s, d)| s as f32 / 32768.0 + d),
    );
    samples.extend(dither(pad, 3));
    let shift = pad as f64 / rate as f64;
    let mut ph: Vec<SynthPhoneme> = Vec::with_capacity(reference.phonemes.len() + 2);
    ph.push(SynthPhoneme {
        mnemonic: "_".into(),
        start_s: 0.0,
        end_s: shift,
        word: None,
    });
    for p in &reference.phonemes {
        ph.push(SynthPhoneme {
            start_s: p.start_s + shift,
            end_s: p.end_s + shift,
            ..p.clone()
        });
    }
    let total = samples.len() as f64 / rate as f64;
    let last_end = ph.last().map_or(0.0, |p| p.end_s);
    ph.push(SynthPhoneme {
        mnemonic: "_".into(),
        start_s: last_end,
        end_s: total,
        word: None,
    });
    (
        Audio {
            sample_rate: rate,
            samples,
        },
        ph,
    )
}

/// Aligns `recording` to `reference` (see the module docs).
pub fn align(
    recording: &Audio,
    reference: &Synthesis,
    opts: &AlignOptions,
) -> Result<Alignment, AlignError> {
    if recording.duration_s() > MAX_AUDIO_S {
        return Err(AlignError::TooLong(recording.duration_s()));
    }
    if reference_speech(reference).is_none() {
        return Err(AlignError::NoPhonemes);
    }
    let top = features::shared_max_hz(recording.sample_rate, reference.sample_rate);
    let rec_f = Features::compute(recording, top);
    let speech = detect_speech(&rec_f)?;
    duration_ratio(&speech, reference)?;
    let (ref_audio, ref_ph) = padded(reference);
    let ref_f = Features::compute(&ref_audio, top);

    let pad = (PAD_S / HOP_S).round() as usize;
    let w0 = speech.first.saturating_sub(pad);
    let w1 = (speech.last + pad).min(rec_f.len());
    let rec_v = rec_f.normalised(w0, w1);
    let ref_v = ref_f.normalised(0, ref_f.len());
    let rec_silent: Vec<bool> = speech.voiced[w0..w1].iter().map(|v| !v).collect();
    let ref_pause: Vec<bool> = (0..ref_v.len())
        .map(|i| {
            let t = features::frame_time(i);
            ref_ph
                .iter()
                .find(|p| t >= p.start_s && t < p.end_s)
                .is_none_or(|p| p.word.is_none())
        })
        .collect();
    let (n, m) = (ref_v.len(), rec_v.len());

    // Coarse pass, then the fine pass about it.
    let (cr, cm) = (dtw::decimate(&ref_v, COARSE), dtw::decimate(&rec_v, COARSE));
    let (cp, cs) = (
        dtw::decimate_flags(&ref_pause, COARSE),
        dtw::decimate_flags(&rec_silent, COARSE),
    );
    let half = (cr.len().max(cm.len()) / 4).max(25);
    let coarse_in = Input {
        reference: &cr,
        recording: &cm,
        reference_pause: &cp,
        recording_silent: &cs,
    };
    let coarse = dtw::warp(&coarse_in, &Band::diagonal(cr.len(), cm.len(), half))
        .or_else(|| {
            dtw::warp(
                &coarse_in,
                &Band::diagonal(cr.len(), cm.len(), cr.len().max(cm.len())),
            )
        })
        .ok_or(AlignError::Mismatch {
            confidence: 0.0,
            min: MIN_CONFIDENCE,
            words_low: reference.words.len(),
            words: reference.words.len(),
        })?;
    let fine_in = Input {
        reference: &ref_v,
        recording: &rec_v,
        reference_pause: &ref_pause,
        recording_silent: &rec_silent,
    };
    let band = Band::around(&coarse.path, COARSE, n, m, FINE_RADIUS);
    let warp = dtw::warp(&fine_in, &band).unwrap_or_else(|| dtw::Warp {
        path: coarse
            .path
            .iter()
            .map(|&(i, j)| ((i * COARSE).min(n - 1), (j * COARSE).min(m - 1)))
            .collect(),
        cost: coarse.cost,
    });

    // Reference frame -> mean recording frame (window-relative).
    let mut sum = vec![0f64; n];
    let mut cnt = vec![0usize; n];
    for &(i, j) in &warp.path {
        sum[i] += j as f64;
        cnt[i] += 1;
    }
    let row_j: Vec<f64> = (0..n)
        .map(|i| {
            if cnt[i] > 0 {
                sum[i] / cnt[i] as f64
            } else {
                f64::NAN
            }
        })
        .collect();
    let offset = w0 as f64 * HOP_S;
    let map_time = |t: f64| -> f64 {
        // Frame centres are at k * HOP + WINDOW / 2 on both sides.
        let x = (t - WINDOW_S / 2.0) / HOP_S;
        let i0 = x.floor().clamp(0.0, (n - 1) as f64) as usize;
        let i1 = (i0 + 1).min(n - 1);
        let f = (x - i0 as f64).clamp(0.0, 1.0);
        let j = row_j[i0] * (1.0 - f) + row_j[i1] * f;
        offset + j * HOP_S + WINDOW_S / 2.0
    };

    // Boundaries: ref_ph[k].start for k >= 1.
    let mut bounds: Vec<f64> = ref_ph.iter().skip(1).map(|p| map_time(p.start_s)).collect();
    if opts.refine {
        refine(&mut bounds, &ref_ph, &ref_v, &rec_v, offset);
    }
    let duration = recording.duration_s();
    let mut phonemes: Vec<AlignedPhoneme> = Vec::with_capacity(ref_ph.len());
    let mut prev = 0.0f64;
    for (k, p) in ref_ph.iter().enumerate() {
        let end = if k + 1 == ref_ph.len() {
            duration
        } else {
            bounds[k].clamp(prev, duration)
        };
        phonemes.push(AlignedPhoneme {
            mnemonic: p.mnemonic.clone(),
            start_s: prev,
            end_s: end,
            word: p.word,
        });
        prev = end;
    }
    if opts.pauses {
        carve_pauses(&mut phonemes, &speech);
    }
    let phonemes = tidy(phonemes);

    // Confidence: the path's cost against a control warp of the same recording onto the
    // reference played backwards (the same sounds in the wrong order: what matching nonsense
    // costs), per coarse recording column.
    let rv = chunks_reversed(&cr, CONTROL_CHUNK);
    let rp = chunks_reversed(&cp, CONTROL_CHUNK);
    let control_in = Input {
        reference: &rv,
        recording: &cm,
        reference_pause: &rp,
        recording_silent: &cs,
    };
    let control = dtw::warp(&control_in, &Band::diagonal(rv.len(), cm.len(), half));
    let own = column_costs(&coarse.path, &cr, &cm);
    let ctrl = control
        .as_ref()
        .map_or_else(|| own.clone(), |c| column_costs(&c.path, &rv, &cm));
    let ratio_of = |js: usize, je: usize| -> f64 {
        let (je, js) = (je.min(own.len()), js.min(own.len()));
        let a: f64 = own[js..je].iter().sum();
        let c: f64 = ctrl[js..je].iter().sum();
        if c > 0.0 { a / c } else { 1.0 }
    };
    let mut words = Vec::with_capacity(reference.words.len());
    let mut low = 0;
    for (w, rw) in reference.words.iter().enumerate() {
        let mine: Vec<&AlignedPhoneme> = phonemes.iter().filter(|p| p.word == Some(w)).collect();
        let (Some(first), Some(last)) = (mine.first(), mine.last()) else {
            continue;
        };
        let (s, e) = (first.start_s, last.end_s);
        let js = (((s - offset) / HOP_S).floor().max(0.0) as usize) / COARSE;
        let je = (((e - offset) / HOP_S).ceil().max(0.0) as usize).div_ceil(COARSE);
        let conf = confidence_of(ratio_of(js, je.max(js + 1)));
        if conf < 0.2 {
            low += 1;
        }
        words.push(AlignedWord {
            text: rw.text.clone(),
            start_s: s,
            end_s: e,
            confidence: conf,
        });
    }
    let confidence = confidence_of(ratio_of(0, own.len()));
    if opts.refuse && confidence < MIN_CONFIDENCE {
        return Err(AlignError::Mismatch {
            confidence,
            min: MIN_CONFIDENCE,
            words_low: low,
            words: words.len(),
        });
    }
    Ok(Alignment {
        phonemes,
        words,
        confidence,
        cost: warp.cost,
        duration_s: duration,
    })
}

/// Syllable-sized chunks of the control reference, coarse frames (200 ms).
const CONTROL_CHUNK: usize = 10;

/// `v` cut into chunks of `n`, the chunks in reverse order, each kept as it is (the same sounds
/// with natural local dynamics, in the wrong order).
fn chunks_reversed<T: Clone>(v: &[T], n: usize) -> Vec<T> {
    v.chunks(n.max(1)).rev().flatten().cloned().collect()
}

/// Cost ratio (path / control) at which confidence is 1, and at which it is 0.
const SURE_RATIO: f64 = 0.75;
const CHANCE_RATIO: f64 = 0.95;

/// Confidence from a cost ratio: 1 at [`SURE_RATIO`] or below, 0 at [`CHANCE_RATIO`] or above.
fn confidence_of(ratio: f64) -> f64 {
    ((CHANCE_RATIO - ratio) / (CHANCE_RATIO - SURE_RATIO)).clamp(0.0, 1.0)
}

/// For each column of the recording: the mean local distance of the path's cells in it.
fn column_costs(path: &[(usize, usize)], r: &[[f32; DIMS]], m: &[[f32; DIMS]]) -> Vec<f64> {
    let mut sum = vec![0f64; m.len()];
    let mut cnt = vec![0usize; m.len()];
    for &(i, j) in path {
        if let (Some(a), Some(b)) = (r.get(i), m.get(j)) {
            sum[j] += features::distance(a, b) as f64;
            cnt[j] += 1;
        }
    }
    sum.iter()
        .zip(&cnt)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect()
}

/// Spectral change at frame `t` of `v`: distance between the mean vectors of the `h` frames
/// before and after.
fn change(v: &[[f32; DIMS]], t: i64, h: i64) -> f32 {
    let n = v.len() as i64;
    if t - h < 0 || t + h > n {
        return 0.0;
    }
    let mut a = [0f32; DIMS];
    let mut b = [0f32; DIMS];
    for k in 0..h {
        for d in 0..DIMS {
            a[d] += v[(t - h + k) as usize][d];
            b[d] += v[(t + k) as usize][d];
        }
    }
    features::distance(&a, &b) / h as f32
}

/// Step 5: moves each boundary to the strongest nearby spectral change of the recording, when
/// the reference changes at that boundary too.
fn refine(
    bounds: &mut [f64],
    ref_ph: &[SynthPhoneme],
    ref_v: &[[f32; DIMS]],
    rec_v: &[[f32; DIMS]],
    offset: f64,
) {
    let h = 4i64;
    // The typical change of the reference at its own boundaries.
    let at = |t: f64| ((t - WINDOW_S / 2.0) / HOP_S).round() as i64 + 1;
    for (k, b) in bounds.iter_mut().enumerate() {
        let rt = ref_ph[k + 1].start_s;
        let rc = change(ref_v, at(rt), h);
        if rc <= 0.0 {
            continue;
        }
        let centre = at(*b - offset);
        let mut best = (0f32, 0i64);
        for dt in -REFINE_FRAMES..=REFINE_FRAMES {
            let c = change(rec_v, centre + dt, h);
            // A mild preference for the warped position.
            let w = c * (1.0 - 0.05 * (dt.abs() as f32));
            if w > best.0 {
                best = (w, dt);
            }
        }
        if best.0 > 0.0 {
            *b += best.1 as f64 * HOP_S;
        }
    }
    // Keep the order.
    for k in 1..bounds.len() {
        if bounds[k] < bounds[k - 1] {
            bounds[k] = bounds[k - 1];
        }
    }
}

/// Step 6: silences of at least [`MIN_PAUSE_S`] at word boundaries become pauses.
fn carve_pauses(ph: &mut Vec<AlignedPhoneme>, speech: &Speech) {
    // Silent runs of the recording, s.
    let runs: Vec<(f64, f64)> = runs_of(&speech.voiced, false)
        .into_iter()
        .map(|(s, k)| {
            (
                (features::frame_time(s) - HOP_S / 2.0).max(0.0),
                features::frame_time(k) - HOP_S / 2.0,
            )
        })
        .filter(|(a, b)| b - a >= MIN_PAUSE_S)
        .collect();
    let mut out: Vec<AlignedPhoneme> = Vec::with_capacity(ph.len() + runs.len());
    let mut i = 0;
    while i < ph.len() {
        let p = ph[i].clone();
        let next_word = ph.get(i + 1).map(|q| q.word);
        // A boundary between two words (or a word and a pause).
        let boundary = next_word.is_some_and(|nw| nw != p.word);
        if boundary {
            let q = &ph[i + 1];
            // Each neighbour keeps at least 20 ms (a phoneme the warp stretched over the silence
            // gives it back).
            let lo = (p.start_s + 0.02).min(p.end_s);
            let hi = (q.end_s - 0.02).max(q.start_s);
            // The longest silent run at the boundary (within 50 ms of it).
            let at = p.end_s;
            let best = runs
                .iter()
                .filter(|(a, b)| *a <= at + 0.05 && *b >= at - 0.05)
                .map(|&(a, b)| (a.max(lo), b.min(hi)))
                .filter(|(a, b)| b - a >= MIN_PAUSE_S)
                .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)));
            if let Some((a, b)) = best {
                // A stop opening the next word keeps part of the silence as its closure.
                let stop = matches!(
                    q.mnemonic.chars().next(),
                    Some('p' | 'b' | 't' | 'd' | 'k' | 'g')
                ) && q.word.is_some();
                let closure = if stop { ((b - a) * 0.5).min(0.06) } else { 0.0 };
                let b = b - closure;
                let mut p = p;
                let mut q = ph[i + 1].clone();
                if p.word.is_none() {
                    // Already a pause: widen it.
                    p.start_s = p.start_s.min(a);
                    p.end_s = p.end_s.max(b);
                    q.start_s = p.end_s;
                    out.push(p);
                    ph[i + 1] = q;
                } else if q.word.is_none() {
                    p.end_s = p.end_s.min(a).max(p.start_s);
                    q.start_s = p.end_s;
                    q.end_s = q.end_s.max(b);
                    out.push(p);
                    ph[i + 1] = q;
                } else {
                    p.end_s = a.max(p.start_s);
                    out.push(p);
                    out.push(AlignedPhoneme {
                        mnemonic: "_".into(),
                        start_s: a.max(out.last().map_or(0.0, |x| x.end_s)),
                        end_s: b,
                        word: None,
                    });
                    q.start_s = b;
                    ph[i + 1] = q;
                }
                i += 1;
                continue;
            }
        }
        out.push(p);
        i += 1;
    }
    *ph = out;
}

/// Contiguous, non-overlapping, pauses merged, zero-length phonemes given at least 5 ms where
/// their neighbours allow (a phoneme of the text is never dropped).
fn tidy(ph: Vec<AlignedPhoneme>) -> Vec<AlignedPhoneme> {
    let mut out: Vec<AlignedPhoneme> = Vec::with_capacity(ph.len());
    for mut p in ph {
        if let Some(last) = out.last() {
            p.start_s = last.end_s;
        }
        p.end_s = p.end_s.max(p.start_s);
        match out.last_mut() {
            Some(last) if last.word.is_none() && p.word.is_none() => last.end_s = p.end_s,
            _ => {
                if p.word.is_none() && p.end_s - p.start_s < 0.02 {
                    // A pause the speaker did not make: give it to the previous phoneme.
                    if let Some(last) = out.last_mut() {
                        last.end_s = p.end_s;
                        continue;
                    }
                }
                out.push(p)
            }
        }
    }
    // Phonemes squeezed to nothing borrow 5 ms from a longer neighbour.
    let min = 0.005;
    for k in 0..out.len() {
        if out[k].word.is_some() && out[k].end_s - out[k].start_s < min {
            let need = min - (out[k].end_s - out[k].start_s);
            if k + 1 < out.len() && out[k + 1].end_s - out[k + 1].start_s > need + min {
                out[k].end_s += need;
                out[k + 1].start_s = out[k].end_s;
            } else if k > 0 && out[k - 1].end_s - out[k - 1].start_s > need + min {
                out[k].start_s -= need;
                out[k - 1].end_s = out[k].start_s;
            }
        }
    }
    out.retain(|p| p.end_s > p.start_s || p.word.is_some());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speech::{SynthPhoneme, SynthWord};

    /// The sample utterance (espeak-ng's pt-br voice, 16 kHz) with its exact phoneme times;
    /// pause-delimited stretches stand for words, and "bonito" (from its `b`) is a word too.
    fn sample() -> Synthesis {
        let wav = include_bytes!("../../../../assets/utterances/ptbr-visemes.wav");
        let tsv = include_str!("../../../../assets/utterances/ptbr-visemes.tsv");
        let a = crate::speech::audio::decode(wav).unwrap();
        let mut phonemes = Vec::new();
        let mut words: Vec<SynthWord> = Vec::new();
        let mut in_word = false;
        for l in tsv.lines().skip(1) {
            let f: Vec<&str> = l.split('\t').collect();
            let (s, e) = (
                f[0].parse::<f64>().unwrap() / 1e3,
                f[1].parse::<f64>().unwrap() / 1e3,
            );
            let pause = f[2].starts_with('_');
            if !pause && (!in_word || f[2] == "b" && words.len() == 2) {
                words.push(SynthWord {
                    text: format!("w{}", words.len()),
                    start_s: s,
                    end_s: e,
                });
            }
            in_word = !pause;
            if let Some(w) = words.last_mut().filter(|_| !pause) {
                w.end_s = e;
            }
            phonemes.push(SynthPhoneme {
                mnemonic: f[2].into(),
                start_s: s,
                end_s: e,
                word: (!pause).then(|| words.len() - 1),
            });
        }
        Synthesis {
            sample_rate: a.sample_rate,
            samples: a.to_i16(),
            phonemes,
            words,
        }
    }

    /// `s` played `factor` times slower (lower pitch and formants, as a larger speaker), with
    /// `gap_s` of silence inserted at `at_s` and low noise over all; the true time of a reference
    /// time `t` is `truth(t)`.
    fn other_speaker(
        s: &Synthesis,
        factor: f64,
        at_s: f64,
        gap_s: f64,
    ) -> (Audio, impl Fn(f64) -> f64) {
        let rate = s.sample_rate as f64;
        let x: Vec<f32> = s.samples.iter().map(|&v| v as f32 / 32768.0).collect();
        let n = (x.len() as f64 * factor) as usize;
        let mut y: Vec<f32> = (0..n)
            .map(|k| {
                let p = k as f64 / factor;
                let i = p.floor() as usize;
                let f = (p - i as f64) as f32;
                let a = x.get(i).copied().unwrap_or(0.0);
                let b = x.get(i + 1).copied().unwrap_or(0.0);
                a * (1.0 - f) + b * f
            })
            .collect();
        let at = (at_s * factor * rate) as usize;
        y.splice(at..at, std::iter::repeat_n(0.0, (gap_s * rate) as usize));
        for (v, d) in y.iter_mut().zip(dither(n + (gap_s * rate) as usize, 9)) {
            *v += d * 10.0;
        }
        let truth = move |t: f64| t * factor + if t >= at_s { gap_s } else { 0.0 };
        (
            Audio {
                sample_rate: s.sample_rate,
                samples: y,
            },
            truth,
        )
    }

    #[test]
    fn aligns_a_slower_lower_voice_with_an_extra_pause() {
        let s = sample();
        // The pause goes where a word starts ("bonito", after "um").
        let at = s
            .phonemes
            .iter()
            .find(|p| p.mnemonic == "b")
            .unwrap()
            .start_s;
        let (rec, truth) = other_speaker(&s, 1.12, at, 0.35);
        let a = align(&rec, &s, &AlignOptions::default()).unwrap();
        assert!(a.confidence > 0.6, "confidence {}", a.confidence);
        // The phonemes in words (not pauses) of the alignment or of the synthesis (two types
        // with the same fields, hence a macro rather than a function).
        macro_rules! in_words {
            ($phonemes:expr) => {
                $phonemes.iter().filter(|p| p.word.is_some())
            };
        }
        // Every reference phoneme is there, in order, covering the recording.
        let names: Vec<&str> = in_words!(a.phonemes).map(|p| p.mnemonic.as_str()).collect();
        let want: Vec<&str> = in_words!(s.phonemes).map(|p| p.mnemonic.as_str()).collect();
        assert_eq!(names, want);
        assert_eq!(a.phonemes[0].start_s, 0.0);
        assert!((a.phonemes.last().unwrap().end_s - rec.duration_s()).abs() < 1e-9);
        let mut err: Vec<f64> = Vec::new();
        let mut got = in_words!(a.phonemes);
        for p in in_words!(s.phonemes) {
            let g = got.next().unwrap();
            err.push((g.start_s - truth(p.start_s)).abs() * 1000.0);
        }
        err.sort_by(f64::total_cmp);
        let median = err[err.len() / 2];
        let p90 = err[err.len() * 9 / 10];
        assert!(
            median < 15.0 && p90 < 40.0,
            "median {median:.1} ms, p90 {p90:.1} ms"
        );
        // The inserted silence is a pause of about its length.
        let pause = a
            .phonemes
            .iter()
            .filter(|p| p.word.is_none())
            .map(|p| (p.end_s - p.start_s, p.start_s))
            .find(|(_, st)| (st - truth(at) + 0.35).abs() < 0.1);
        assert!(
            pause.is_some_and(|(d, _)| d > 0.25),
            "no pause near {:.2} s: {:?}",
            truth(at) - 0.35,
            a.phonemes
                .iter()
                .filter(|p| p.word.is_none())
                .collect::<Vec<_>>()
        );
    }

    #[test]
    fn refuses_silence_and_wild_durations() {
        let s = sample();
        let quiet = Audio {
            sample_rate: 16000,
            samples: dither(16000 * 3, 4).collect(),
        };
        assert!(matches!(
            align(&quiet, &s, &AlignOptions::default()),
            Err(AlignError::NoSpeech { .. })
        ));
        // The utterance, then ten times its length of more speech-like sound (itself, repeated).
        let one = Audio::from_i16(s.sample_rate, &s.samples);
        let mut long = one.clone();
        for _ in 0..9 {
            long.samples.extend_from_slice(&one.samples);
        }
        assert!(matches!(
            align(&long, &s, &AlignOptions::default()),
            Err(AlignError::Duration { .. })
        ));
    }

    #[test]
    fn refuses_a_recording_of_other_words() {
        // The sample reversed in time: the same voice, the same spectrum on average, no match.
        let s = sample();
        let mut rec = Audio::from_i16(s.sample_rate, &s.samples);
        rec.samples.reverse();
        let e = align(&rec, &s, &AlignOptions::default()).unwrap_err();
        assert!(matches!(e, AlignError::Mismatch { .. }), "{e}");
    }
}
