//! Speech in, end to end: `say` (espeak-ng's own timings), `align` (a recording to its text),
//! `--audio/--text` on the animating commands, and the bad inputs of issue 14. The espeak tests
//! run with `cargo test -p visema-play --features espeak`; without libespeak-ng's data they are
//! reported as skipped (`visema_testkit::skip`: on stderr, and a failure under `CI=true`). Without the feature, the commands must say how to
//! enable it.

mod common;

use common::*;

#[cfg(not(feature = "espeak"))]
#[test]
fn without_the_feature_the_commands_say_how_to_enable_it() {
    let d = scratch("speech-nofeature");
    let pack = sphere_pack(&d);
    let wav = d.join("x.wav");
    std::fs::write(&wav, visema_play::wav::pcm16_mono(16000, &[0; 1600])).unwrap();
    for args in [
        vec!["say", "Bom dia", "-o", "x.TextGrid"],
        vec!["align", "x.wav", "--text", "Bom dia", "-o", "y.TextGrid"],
        vec![
            "render",
            s(&pack),
            "--audio",
            "x.wav",
            "--text",
            "Bom dia",
            "-o",
            "out.gif",
        ],
    ] {
        let e = run_err(&d, &args);
        assert!(e.contains("--features espeak"), "{e}");
    }
    assert!(!d.join("x.TextGrid").exists() && !d.join("y.TextGrid").exists());
}

#[test]
fn the_phone_source_needs_a_transcription_or_audio_with_text() {
    let (d, pack, tg) = sphere_and_textgrid("speech-source");
    for (args, want) in [
        (vec!["trace", s(&pack)], "no phones"),
        (
            vec!["trace", s(&pack), "--text", "Bom dia"],
            "--text needs --audio",
        ),
        (
            vec![
                "trace",
                s(&pack),
                s(&tg),
                "--text",
                "Bom dia",
                "--audio",
                "x.wav",
            ],
            "not both",
        ),
    ] {
        let e = run_err(&d, &args);
        assert!(e.contains(want), "{args:?}: {e}");
    }
}

#[cfg(feature = "espeak")]
mod with_espeak {
    use std::path::Path;

    use super::*;
    use visema_play::speech::{self, Dialect, VoiceSpec, phonemes};
    use visema_testkit::{Missing, require};

    /// espeak-ng synthesises here (the library found its voice data), or what is missing.
    fn espeak() -> Result<(), Missing> {
        speech::espeak::info().map(|_| ()).map_err(|e| {
            Missing::new(
                "espeak-ng's voice data",
                e.to_string(),
                "apt-get install espeak-ng libespeak-ng-dev",
            )
        })
    }

    /// Intervals (start, end, label) of one tier of a TextGrid file.
    fn tier(path: &Path, name: &str) -> Vec<(f64, f64, String)> {
        let t = visema_formats::transcript::read(
            &std::fs::read(path).unwrap(),
            &visema_formats::transcript::ReadOptions {
                tier: Some(name.into()),
                ..visema_formats::transcript::ReadOptions::new(path.display().to_string())
            },
        )
        .unwrap();
        t.segments
            .into_iter()
            .map(|s| (s.start, s.end, s.label))
            .collect()
    }

    #[test]
    fn say_gives_espeaks_own_timings_in_every_format() {
        require!(
            "`say` in every output format, with espeak-ng's own timings",
            espeak()
        );
        let d = scratch("speech-say");
        let text = "Minha mãe faz um bolo gostoso.";
        for out in ["bolo.TextGrid", "bolo.wav", "bolo.json"] {
            let o = run(&d, &["say", text, "-o", out]);
            assert!(o.status.success(), "{out}: {}", stderr(&o));
        }
        // The committed sample was made by another program from the same events: the same
        // phones at the same milliseconds.
        let tsv =
            std::fs::read_to_string(visema_testkit::asset("utterances/ptbr-bolo.tsv")).unwrap();
        let want: Vec<(f64, String)> = tsv
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split('\t').collect();
                (f[0].parse::<f64>().unwrap() / 1000.0, f[3].to_string())
            })
            .filter(|(_, ipa)| !ipa.is_empty())
            .collect();
        let got: Vec<(f64, f64, String)> = tier(&d.join("bolo.TextGrid"), "phones")
            .into_iter()
            .filter(|t| !t.2.is_empty())
            .collect();
        assert_eq!(got.len(), want.len(), "{got:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g.0 - w.0).abs() < 0.0015, "{g:?} vs {w:?}");
        }
        let words: Vec<String> = tier(&d.join("bolo.TextGrid"), "words")
            .into_iter()
            .map(|w| w.2)
            .filter(|w| !w.is_empty())
            .collect();
        assert_eq!(words, ["Minha", "mãe", "faz", "um", "bolo", "gostoso"]);
        let info = visema_play::wav::parse(&std::fs::read(d.join("bolo.wav")).unwrap()).unwrap();
        let end = tier(&d.join("bolo.TextGrid"), "phones").last().unwrap().1;
        assert!((info.duration_s() - end).abs() < 0.002);
        let json = std::fs::read_to_string(d.join("bolo.json")).unwrap();
        assert!(json.contains("\"label\":\"ɲ\""), "{json}");
        // English: its own reading of the mnemonics (a is æ in "cat").
        run_ok(
            &d,
            &[
                "say",
                "The cat sat on the mat.",
                "--voice",
                "en-us",
                "-o",
                "en.TextGrid",
            ],
        );
        let phones: Vec<String> = tier(&d.join("en.TextGrid"), "phones")
            .into_iter()
            .map(|t| t.2)
            .collect();
        assert!(phones.contains(&"æ".to_string()), "{phones:?}");
    }

    /// A long, varied text for each voice: what real synthesis emits.
    const PT_TEXT: &str = "Ontem à noite, o pãozinho quente da padaria custava três reais e cinquenta centavos. \
        Hoje, porém, a senhora Conceição pediu açúcar, manteiga, leite condensado e chocolate em pó. \
        O irmão do João trabalha numa fábrica de brinquedos em Porto Alegre; já a filha mais velha estuda \
        engenharia química no Rio de Janeiro. Quem vê cara não vê coração! Você quer ir ao cinema, \
        ao teatro ou ao museu? Os pássaros cantavam; as crianças brincavam no jardim, e o cachorro latia \
        para o carteiro. Exceção, excelente, táxi, fixo, tóxico, hífen, pólen, órfão, ímã, mãe, põe, \
        cães, lhama, ninho, trabalho, rrr, guerra, gueixa, pinguim, quinze, quatro, cinquenta, \
        advogado, pneu, psicólogo, ritmo, admirar, obter, subsolo, 1987, 23 de maio, Dr. Silva.";
    const EN_TEXT: &str = "Yesterday evening the quick brown fox jumped over the lazy dog near the river. \
        She thought they'd measure the azure treasure at leisure, though nobody believed her. \
        Why would you choose the judge's orange fudge when there's chocolate, vanilla and strawberry? \
        The boy's toy, the cow's bough, the hour of our power, fire, tire, pure, cure, year, air, \
        hair, car, four, poor, tour, bird, word, nurse, bathe, breath, thin, this, ship, measure, \
        singing, bottle, button, little, rhythm, squirrel, awful, naïve café, Ms. Smith paid $42.50 \
        on March 3rd, 2021, at 10:45 a.m.; wow, huh, oh, ahem!";

    #[test]
    fn every_phoneme_the_voices_emit_is_mapped() {
        require!(
            "every phoneme the espeak-ng voices emit has a phone",
            espeak()
        );
        for (voice, text, dialect) in [
            ("pt-br", PT_TEXT, Dialect::Portuguese),
            ("en-us", EN_TEXT, Dialect::EnglishUs),
        ] {
            let mut seen = std::collections::BTreeSet::new();
            for rate in [120, 175, 300] {
                let s = speech::synthesize(
                    text,
                    &VoiceSpec {
                        rate_wpm: rate,
                        ..VoiceSpec::new(voice)
                    },
                )
                .unwrap();
                seen.extend(s.phonemes.iter().map(|p| p.mnemonic.clone()));
            }
            assert!(
                seen.len() > 35,
                "{voice}: only {} phonemes: {seen:?}",
                seen.len()
            );
            let unknown = phonemes::unknown(seen.iter().map(String::as_str), dialect);
            assert!(unknown.is_empty(), "{voice}: no mapping for {unknown:?}");
        }
    }

    /// The sound phonemes of the installed phoneme table `name` with the tables it includes,
    /// read from espeak-ng's `phontab` (the library's own data).
    fn installed_table(name: &str) -> Vec<String> {
        let (_, data) = speech::espeak::info().unwrap();
        let b = std::fs::read(Path::new(&data).join("phontab")).unwrap();
        let n = b[0] as usize;
        let mut p = 4;
        // (name, 1 + index of the included table, [(code, mnemonic, type)]).
        type Table = (String, usize, Vec<(u8, String, u8)>);
        let mut tabs: Vec<Table> = Vec::new();
        for _ in 0..n {
            let (count, includes) = (b[p] as usize, b[p + 1] as usize);
            p += 4;
            let tname: String = b[p..p + 32]
                .iter()
                .take_while(|&&c| c != 0)
                .map(|&c| c as char)
                .collect();
            p += 32;
            let mut ph = Vec::new();
            for _ in 0..count {
                let m: String = b[p..p + 4]
                    .iter()
                    .take_while(|&&c| c != 0)
                    .map(|&c| c as char)
                    .collect();
                ph.push((b[p + 10], m, b[p + 11]));
                p += 16;
            }
            tabs.push((tname, includes, ph));
        }
        let mut chain = Vec::new();
        let mut i = tabs.iter().position(|t| t.0 == name).unwrap();
        while !chain.contains(&i) {
            chain.push(i);
            i = tabs[i].1.saturating_sub(1);
        }
        let mut by_code = std::collections::BTreeMap::new();
        for &c in chain.iter().rev() {
            for (code, m, kind) in &tabs[c].2 {
                by_code.insert(*code, (m.clone(), *kind));
            }
        }
        // Types 1 (stress) and 9 (virtual) are never sounds.
        by_code
            .into_values()
            .filter(|(m, k)| !m.is_empty() && *k != 1 && *k != 9)
            .map(|(m, _)| m)
            .collect()
    }

    #[test]
    fn every_phoneme_of_the_installed_tables_is_mapped() {
        require!(
            "every phoneme of the installed espeak-ng tables has a phone",
            espeak()
        );
        for (table, dialect) in [("pt", Dialect::Portuguese), ("en-us", Dialect::EnglishUs)] {
            let all = installed_table(table);
            assert!(all.len() > 100, "{table}: {all:?}");
            let unknown = phonemes::unknown(all.iter().map(String::as_str), dialect);
            assert!(unknown.is_empty(), "{table}: no mapping for {unknown:?}");
        }
    }

    #[test]
    fn align_finds_another_voices_boundaries() {
        require!("`align` finding another voice's phone boundaries", espeak());
        let d = scratch("speech-align");
        let text = "O carro caro chegou cedo à estação de trem.";
        let spk = ["--variant", "f4", "--rate", "210", "--pitch", "80"];
        for out in ["spk.wav", "truth.TextGrid"] {
            let mut a = vec!["say", text, "-o", out];
            a.extend(spk);
            assert!(run(&d, &a).status.success());
        }
        run_ok(
            &d,
            &[
                "align",
                "spk.wav",
                "--text",
                text,
                "--lang",
                "pt-BR",
                "-o",
                "got.TextGrid",
            ],
        );
        let truth = tier(&d.join("truth.TextGrid"), "phones");
        let got = tier(&d.join("got.TextGrid"), "phones");
        let (t, g): (Vec<_>, Vec<_>) = (
            truth.iter().filter(|x| !x.2.is_empty()).collect(),
            got.iter().filter(|x| !x.2.is_empty()).collect(),
        );
        assert_eq!(
            t.iter().map(|x| &x.2).collect::<Vec<_>>(),
            g.iter().map(|x| &x.2).collect::<Vec<_>>()
        );
        let mut e: Vec<f64> = t
            .iter()
            .zip(&g)
            .map(|(a, b)| (a.0 - b.0).abs() * 1000.0)
            .collect();
        e.sort_by(f64::total_cmp);
        assert!(
            e[e.len() / 2] < 20.0 && e[e.len() * 9 / 10] < 50.0,
            "errors ms {e:?}"
        );
        let conf = tier(&d.join("got.TextGrid"), "confidence");
        assert!(
            conf.iter()
                .filter(|c| !c.2.is_empty())
                .all(|c| c.2.parse::<f64>().is_ok())
        );
    }

    #[test]
    fn real_recordings_align_in_order_and_cover_the_audio() {
        require!("`align` on the FalaBrasil recordings", espeak());
        let fb = visema_testkit::testdata("speech-ptbr/falabrasil");
        let d = scratch("speech-real");
        for name in ["M-001", "coxinha", "falabrasil"] {
            let wav = fb.join(format!("{name}.wav"));
            let txt = fb.join(format!("{name}.txt"));
            let out = d.join(format!("{name}.TextGrid"));
            let o = run(
                &d,
                &["align", s(&wav), "--text-file", s(&txt), "-o", s(&out)],
            );
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            let words: Vec<String> = tier(&out, "words")
                .into_iter()
                .map(|w| w.2)
                .filter(|w| !w.is_empty())
                .collect();
            let want: Vec<String> = std::fs::read_to_string(&txt)
                .unwrap()
                .split_whitespace()
                .map(str::to_string)
                .collect();
            assert_eq!(words, want, "{name}");
            let phones = tier(&out, "phones");
            let dur = visema_play::wav::parse(&std::fs::read(&wav).unwrap())
                .unwrap()
                .duration_s();
            assert!((phones.last().unwrap().1 - dur).abs() < 1e-3);
            // The speech starts after the recording's leading silence.
            let first = phones.iter().find(|p| !p.2.is_empty()).unwrap();
            if name == "coxinha" {
                assert!(
                    first.0 > 1.2,
                    "coxinha's speech starts at 1.4 s, not {}",
                    first.0
                );
            }
        }
    }

    #[test]
    fn the_animating_commands_align_on_the_fly() {
        require!(
            "trace, export, plot and render aligning --audio with --text",
            espeak()
        );
        let d = scratch("speech-onthefly");
        let pack = sphere_pack(&d);
        assert!(
            run(
                &d,
                &[
                    "say",
                    "Bom dia, tudo bem?",
                    "--variant",
                    "m2",
                    "-o",
                    "bd.wav"
                ]
            )
            .status
            .success()
        );
        let t = ["--audio", "bd.wav", "--text", "Bom dia, tudo bem?"];
        let mut trace = vec!["trace", s(&pack), "-o", "t.csv"];
        trace.extend(t);
        run_ok(&d, &trace);
        let csv = std::fs::read_to_string(d.join("t.csv")).unwrap();
        let dur = visema_play::wav::parse(&std::fs::read(d.join("bd.wav")).unwrap())
            .unwrap()
            .duration_s();
        assert_eq!(csv.lines().count() - 1, (dur * 25.0).ceil() as usize);
        // Bilabial closures appear: the b of "bom" gives a p viseme row.
        assert!(
            csv.lines().any(|l| l.split(',').nth(1) == Some("b")),
            "{csv}"
        );
        for (cmd, out) in [("export", "x.glb"), ("plot", "x.svg"), ("render", "x.gif")] {
            let mut a = vec![cmd, s(&pack), "-o", out];
            a.extend(t);
            if cmd == "render" {
                a.extend(["--size", "64x64", "--fps", "10"]);
            }
            let o = run(&d, &a);
            assert!(o.status.success(), "{cmd}: {}", stderr(&o));
            assert!(std::fs::metadata(d.join(out)).unwrap().len() > 100);
        }
    }

    #[test]
    fn bad_inputs_get_one_line_naming_the_file_and_leave_nothing() {
        require!("`say` and `align` refusing bad inputs", espeak());
        let d = scratch("speech-bad");
        let text = "Minha mãe faz um bolo gostoso.";
        assert!(run(&d, &["say", text, "-o", "bolo.wav"]).status.success());
        // No speech: one second of silence with a little noise.
        let noise: Vec<i16> = (0..16000).map(|i| ((i * 7919) % 13) as i16 - 6).collect();
        std::fs::write(
            d.join("quiet.wav"),
            visema_play::wav::pcm16_mono(16000, &noise),
        )
        .unwrap();
        // A wrong sample format: µ-law.
        let mut mulaw = visema_play::wav::pcm16_mono(8000, &[0; 800]);
        mulaw[20] = 7;
        std::fs::write(d.join("mulaw.wav"), mulaw).unwrap();
        // Ten times longer than the text takes: the sentence said ten times over.
        let one = std::fs::read(d.join("bolo.wav")).unwrap();
        let info = visema_play::wav::parse(&one).unwrap();
        let body = &one[info.data_offset as usize..];
        let samples: Vec<i16> = body
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .cycle()
            .take(body.len() / 2 * 10)
            .collect();
        std::fs::write(
            d.join("long.wav"),
            visema_play::wav::pcm16_mono(info.sample_rate, &samples),
        )
        .unwrap();
        std::fs::write(d.join("empty.txt"), "  \n").unwrap();
        let cases: [(&[&str], &str, &str); 6] = [
            (
                &["align", "quiet.wav", "--text", text],
                "quiet.wav",
                "no speech",
            ),
            (
                &["align", "mulaw.wav", "--text", text],
                "mulaw.wav",
                "µ-law",
            ),
            (
                &["align", "bolo.wav", "--text-file", "empty.txt"],
                "empty.txt",
                "empty",
            ),
            (
                &[
                    "align",
                    "bolo.wav",
                    "--text",
                    "The quick brown fox jumps over the lazy dog and it was good",
                ],
                "--text",
                "English",
            ),
            (
                &["align", "long.wav", "--text", text],
                "long.wav",
                "cannot be the same utterance",
            ),
            (
                &[
                    "align",
                    "bolo.wav",
                    "--text",
                    "O rato roeu a roupa do rei de Roma",
                ],
                "bolo.wav",
                "does not match",
            ),
        ];
        for (args, file, why) in cases {
            let mut a = args.to_vec();
            a.extend(["-o", "out.TextGrid"]);
            let o = run(&d, &a);
            let e = stderr(&o);
            let last = e.lines().last().unwrap_or("");
            assert!(!o.status.success(), "{args:?} succeeded");
            assert!(last.contains(file) && last.contains(why), "{args:?}: {e}");
            assert!(last.starts_with("visema-play: error:"), "{e}");
            assert!(!d.join("out.TextGrid").exists(), "{args:?} left output");
        }
        let o = run(&d, &["say", "  ", "-o", "x.wav"]);
        assert!(!o.status.success() && stderr(&o).contains("empty"));
        assert!(!d.join("x.wav").exists());
    }
}
