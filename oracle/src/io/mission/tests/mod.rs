use super::*;

pub(super) fn read(name: &str, text: &str) -> Result<Mission, MissionError> {
    read_mission_from(Path::new(name), text.as_bytes())
}

/// One to `most` random decimal digits.
pub(super) fn random_digits(rng: &mut impl rand::Rng, most: usize) -> String {
    (0..rng.gen_range(1..=most)).map(|_| char::from(b'0' + rng.gen_range(0..10u8))).collect()
}

mod decimal;
mod shortest;

const GOOD: &str = "0 3.0 0.0 -32.2185 0 0 0 0 0 0 0 0 0 0 0 1\n0.1 2.7 0.0 -32.2185 0 -0.0 0 0.0 0.3 0.080000006 0.1 0.0 0.0 0.0 0.0 0\n";

/// A chunk is cut into parts of whole lines, each about as long: within a line of its
/// share, and together the whole text.
#[test]
fn chunks_are_cut_into_parts_about_as_long() {
    let text = "0.1 2 3\n".repeat(300);
    for n in 1..6 {
        let parts = split_at_lines(text.as_bytes(), n);
        assert_eq!(parts.concat(), text.as_bytes());
        assert_eq!(parts.len(), n);
        for part in &parts {
            assert!(
                part.ends_with(b"\n") && part.len().abs_diff(text.len() / n) <= 8,
                "{n}: {}",
                part.len()
            );
        }
    }
}

/// `read_mission` takes the fast path for a plain file only: the records are the same
/// either way, so only `read_whole` itself tells.
#[test]
fn the_whole_file_fast_path_reads_plain_files_only() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.dat");
    std::fs::write(&path, GOOD).unwrap();
    let records = read_mission(&path).unwrap().records;
    assert_eq!(records.len(), 2);
    assert_eq!(read_whole(&path, Format::Dat), Some(records));
    assert_eq!(read_whole(dir.path(), Format::Dat), None, "a folder");
    assert_eq!(read_whole(&dir.path().join("none.dat"), Format::Dat), None, "no file");
}

/// The whole-file reader's fast path reads what the streaming reader reads, and leaves to
/// it (`None`) everything it would refuse or that is not a plain decimal.
#[test]
fn the_fast_path_reads_as_the_streaming_reader_or_leaves_it_to_it() {
    let stream = |format: Format, text: &str| {
        MissionReader::new(Path::new("m"), format, text.as_bytes()).collect::<Result<Vec<_>, _>>()
    };
    let fast = |format: Format, text: &str| read_fast(format, text.as_bytes(), text.len() as u64);
    let csv = format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', ","));
    let spelled = GOOD
        .replace("3.0 ", "+3.0 ")
        .replace("2.7 ", "27e-1 ")
        .replace(" 0.3 ", " .3 ")
        .replace(" 0.1 ", " 1E-1 ");
    for (format, text) in [
        (Format::Dat, GOOD.to_string()),
        (Format::Dat, GOOD.replace('\n', "\r\n")),
        (Format::Dat, spelled.clone()),
        (Format::Csv, csv.clone()),
        (Format::Csv, format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', " , "))),
    ] {
        let records = fast(format, &text).unwrap_or_else(|| panic!("{format:?} {text:?}"));
        assert_eq!(Ok(records), stream(format, &text), "{text:?}");
    }
    assert_eq!(
        fast(Format::Dat, &spelled),
        fast(Format::Dat, GOOD),
        "another spelling, the same readings"
    );
    let refused = [
        GOOD.trim_end().to_string(),
        GOOD.replacen('\n', "\n\n", 1),
        GOOD.replacen("3.0", "inf", 1),
        GOOD.replacen("3.0", "3.0x", 1),
        // A general token (not a short decimal) that goes on after its number: taken as
        // two (`3e0`, `.0`) it would make the count right.
        GOOD.replacen("3.0 0.0", "3e0.0", 1),
        GOOD.replacen("3.0", "0x3", 1),
        GOOD.replacen(" 1\n", " 2\n", 1),
        GOOD.replacen(" 1\n", " 1 7\n", 1),
        format!("{}{}", GOOD.lines().nth(1).unwrap(), "\n").repeat(2).replacen("0.1 ", "0.2 ", 1),
        String::new(),
    ];
    for text in refused {
        assert_eq!(fast(Format::Dat, &text), None, "{text:?}");
    }
    assert_eq!(fast(Format::Csv, GOOD), None, "no header");
    // Found by `cargo fuzz` (crash-fc5a1514): a part boundary inside a character panicked.
    for threads in 1..8 {
        let text = format!("{GOOD}ף=0.0070 0.3\n{}", "ףף\n".repeat(threads));
        let mut records = vec![];
        assert_eq!(
            parse_chunk(Format::Dat, text.as_bytes(), threads, &mut records),
            None,
            "{threads}"
        );
        assert!(split_at_lines(text.as_bytes(), threads).concat() == text.as_bytes());
    }
    // Longer than one chunk, and a length hint that is short: still the same records.
    let line = GOOD.lines().nth(1).unwrap();
    let rest = line.split_once(' ').unwrap().1;
    let long: String =
        (0..CHUNK_BYTES / 60).map(|k| format!("{}.{} {rest}\n", k / 10, k % 10)).collect();
    let records = read_fast(Format::Dat, long.as_bytes(), 10).unwrap();
    assert_eq!(Ok(records), stream(Format::Dat, &long));
}

/// A `traject.dat` of about three stream chunks: its line (the time left out), how many
/// lines, the text (times 0, 0.1, …).
fn three_chunks() -> (String, usize, String) {
    let line = GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap();
    let lines = 3 * STREAM_CHUNK_BYTES / line.len();
    let long =
        (0..lines).map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1)).collect();
    (line, lines, long)
}

/// The fast path alone reads a plain file of several chunks whole; at a doubt it says how
/// many records it handed over (whole chunks before the doubt's); an empty file is the
/// streaming reader's, and so is anything but a regular file.
#[test]
fn the_fast_stream_reads_plain_files_whole_and_counts_what_it_handed_before_a_doubt() {
    let dir = tempfile::tempdir().unwrap();
    let (_, lines, long) = three_chunks();
    let fast = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let Some(Stage::Fast { mut chunks, threads, mut previous, mut handed }) =
            fast_stage(&path, Format::Dat, STREAM_CHUNK_BYTES)
        else {
            panic!("{name}: a regular file")
        };
        let mut sizes = vec![];
        let result = loop {
            match next_fast_block(&mut chunks, threads, (&mut previous, &mut handed), vec![]) {
                Ok(Some(block)) => sizes.push(block.len()),
                Ok(None) => break Ok(()),
                Err(at) => break Err(at),
            }
        };
        (result, sizes, handed)
    };
    let (result, sizes, handed) = fast("long.dat", &long);
    assert_eq!((result, handed), (Ok(()), lines));
    assert!(sizes.len() >= 3 && sizes.iter().sum::<usize>() == lines, "{sizes:?}");
    let late = long.lines().take(5 * lines / 6).map(|l| format!("{l}\n")).collect::<String>()
        + "x"
        + &long.lines().skip(5 * lines / 6).collect::<Vec<_>>().join("\n")
        + "\n";
    let (result, sizes, handed) = fast("late.dat", &late);
    assert_eq!(result, Err(handed));
    assert!(
        handed > 0
            && handed < 5 * lines / 6
            && sizes.len() >= 2
            && sizes.iter().sum::<usize>() == handed,
        "{handed} {sizes:?}"
    );
    assert_eq!(fast("empty.dat", "").0, Err(0));
    assert!(fast_stage(dir.path(), Format::Dat, STREAM_CHUNK_BYTES).is_none(), "a folder");
    // Long enough that the records handed times a block's exceed the record ceiling (so a
    // ceiling test that multiplied would give up): still read whole by the fast path.
    let (line, per_chunk) = (GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap(), lines / 3);
    let chunks = MAX_RECORDS / (per_chunk * per_chunk) + 2;
    let many: String = (0..chunks * per_chunk)
        .map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1))
        .collect();
    assert_eq!(fast("many.dat", &many).0, Ok(()));
}

/// Where the streaming reader takes over: the records past those handed over, in blocks,
/// the last one short; a missing file is the streaming reader's to refuse.
#[test]
fn the_streaming_reader_takes_over_past_the_records_handed() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, long) = three_chunks();
    std::fs::write(dir.path().join("long.dat"), &long).unwrap();
    let path = dir.path().join("long.dat");
    let all: Vec<MissionRecord> = MissionReader::open(&path).unwrap().map(Result::unwrap).collect();
    let Stage::Streaming { mut reader, handed, mut error } = streaming_stage(&path, 5) else {
        panic!("the file opens")
    };
    let (mut sizes, mut rest) = (vec![], vec![]);
    while let Some(block) = next_streamed_block(&mut reader, handed, &mut error, vec![]) {
        let block = block.unwrap();
        sizes.push(block.len());
        rest.extend(block);
    }
    assert_eq!(rest, all[5..]);
    assert!(
        sizes.len() > 2 && sizes[..sizes.len() - 1].iter().all(|&n| n == STREAM_BLOCK_RECORDS),
        "{sizes:?}"
    );
    assert!(matches!(
        streaming_stage(&dir.path().join("missing.dat"), 0),
        Stage::Unopened(Some(_))
    ));
}

/// `stream_mission` hands over `read_mission`'s records, or its error after the records
/// before it, in blocks: on files of several chunks, with a line the fast path leaves to
/// the streaming reader or one it refuses in a late chunk, time going back across a chunk
/// boundary, an empty file, a bad header, a missing file.
#[test]
fn a_streamed_mission_is_the_read_mission() {
    let dir = tempfile::tempdir().unwrap();
    let (line, lines, long) = three_chunks();
    let at = |k: usize, text: &str| text.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1);
    let late = 5 * lines / 6;
    let edit = |k: usize, edit: &dyn Fn(&str) -> String| {
        long.lines()
            .enumerate()
            .map(|(i, l)| if i == k { edit(l) } else { l.to_string() } + "\n")
            .collect::<String>()
    };
    let cases = [
        ("long.dat", long.clone()),
        ("long.csv", format!("{}\n{}", FIELDS.join(","), long.replace(' ', ","))),
        ("spelled.dat", edit(late, &|l| l.replacen(" 3.0 ", " +3.0 ", 1))),
        ("refused.dat", edit(late, &|l| l.replacen(" 3.0 ", " x ", 1))),
        ("backwards.dat", edit(lines / 3, &|_| at(0, &line).trim_end().to_string())),
        ("truncated.dat", long.trim_end().to_string()),
        ("short.dat", GOOD.to_string()),
        ("empty.dat", String::new()),
        ("header.csv", long.clone()),
    ];
    for (name, text) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, &text).unwrap();
        let (mut streamed, mut sizes) = (vec![], vec![]);
        let error = stream_mission(&path, |blocks| {
            for block in blocks {
                let block = block?;
                sizes.push(block.len());
                streamed.extend_from_slice(&block);
            }
            Ok(())
        })
        .unwrap();
        match read_mission(&path) {
            Ok(mission) => assert_eq!((error, &streamed), (Ok(()), &mission.records), "{name}"),
            Err(expected) => {
                assert_eq!(error, Err(expected.clone()), "{name}");
                let before = expected.line.saturating_sub(1 + usize::from(name.ends_with(".csv")));
                let read: Vec<MissionRecord> =
                    MissionReader::open(&path).unwrap().take(before).map(Result::unwrap).collect();
                assert_eq!(streamed, read, "{name}: the records before the error");
            }
        }
        assert!(
            sizes.len() > 1 || streamed.len() * line.len() < STREAM_CHUNK_BYTES,
            "{name}: {sizes:?}"
        );
        assert!(
            sizes.iter().all(|&n| n > 0 && n * line.len() <= STREAM_CHUNK_BYTES),
            "{name}: {sizes:?}"
        );
    }
    let missing = dir.path().join("missing.dat");
    let blocks = stream_mission(&missing, |blocks| {
        blocks.map(|block| block.map(|b| b.len())).collect::<Vec<_>>()
    })
    .unwrap();
    assert_eq!(blocks, vec![Err(read_mission(&missing).unwrap_err())]);
    assert!(stream_mission(Path::new("m.txt"), |_| ()).is_err());
}

#[test]
fn reads_both_precisions_from_the_text() {
    let m = read("m.dat", GOOD).unwrap();
    assert_eq!(m.records.len(), 2);
    assert_eq!(m.records[1].single[9], 0.080000006f32);
    assert_eq!(m.records[1].wide[9], 0.080000006f64);
    assert!(m.records[0].gps_fix());
    assert!(m.records[1].single[5].is_sign_negative());
}

#[test]
fn dat_and_csv_round_trip() {
    let m = read("m.dat", GOOD).unwrap();
    for (format, name) in [(Format::Dat, "x.dat"), (Format::Csv, "x.csv")] {
        let mut out = vec![];
        write_records(format, &m.records, &mut out).unwrap();
        let back = read(name, std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(back, m);
    }
}

fn error(name: &str, text: &str) -> String {
    read(name, text).unwrap_err().to_string()
}

/// A reader that fails after its first bytes, as a disk or a pipe can.
struct Failing(&'static [u8]);

impl io::Read for Failing {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.0.is_empty() {
            return Err(io::Error::other("device gone"));
        }
        let n = self.0.len().min(buf.len());
        buf[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}

#[test]
fn a_read_error_is_not_taken_for_bad_text_and_a_repeated_time_is_refused() {
    let input = io::BufReader::new(Failing(b"0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1\n"));
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, input)
        .collect::<Result<Vec<_>, _>>()
        .unwrap_err();
    assert_eq!(e.to_string(), "m.dat:2: cannot read: device gone", "at the line being read");
    let same = format!("{GOOD}{}", GOOD.lines().last().unwrap().to_string() + "\n");
    assert_eq!(
        read("m.dat", &same).unwrap_err().to_string(),
        "m.dat:3: field `time`: time does not advance: 0.1 again after 0.1 (every record must come \
         later than the one before; a filter cannot step by 0 s)",
        "a record at the time of the one before: a step of 0 s"
    );
    // 2²⁴ s and 0.5 s later are one single float (its ulp there is 2 s): the LISP port
    // would step by 0 s.
    let collapsed = GOOD.replacen("0.1 ", "16777216.5 ", 1).replacen("0 ", "16777216 ", 1);
    let e = read("m.dat", &collapsed).unwrap_err().to_string();
    assert!(e.starts_with("m.dat:2: field `time`: time does not advance as a single float"), "{e}");
    assert_eq!(
        read_fast(Format::Dat, same.as_bytes(), same.len() as u64),
        None,
        "the fast path leaves it to the reader"
    );
}

#[test]
fn invalid_utf8_long_lines_and_invisible_bytes_are_named_at_their_line() {
    let mut bytes = GOOD.as_bytes().to_vec();
    bytes.extend_from_slice(b"0.2 \xff 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &bytes[..])
        .collect::<Result<Vec<_>, _>>()
        .unwrap_err();
    assert_eq!(e.to_string(), "m.dat:3: not UTF-8 text: expected ASCII numbers");
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &b"\xff\n"[..])
        .collect::<Result<Vec<_>, _>>()
        .unwrap_err();
    assert_eq!(e.line, 1, "line 1, not the whole file");
    let long = format!("{GOOD}{}\n", "0 ".repeat(MAX_LINE_BYTES));
    assert_eq!(
        error("m.dat", &long),
        format!("m.dat:3: line longer than {} KiB: expected 16 numbers", MAX_LINE_BYTES / 1024)
    );
    // The limit is 64 KiB: a line of 60 000 bytes (16 numbers padded with spaces) reads.
    assert_eq!(MAX_LINE_BYTES, 65_536);
    let padded = format!("{GOOD}0.2{}\n", " 0".repeat(15))
        .replace("0.2 ", &format!("0.2{}", " ".repeat(60_000)));
    assert_eq!(
        read("m.dat", &padded).unwrap().records.len(),
        3,
        "a long line under the limit is read"
    );
    let line = format!("0.2{}\n", " 0".repeat(15));
    let exact = format!(
        "{GOOD}{}",
        line.replace("0.2 ", &format!("0.2{}", " ".repeat(MAX_LINE_BYTES - line.len() + 1)))
    );
    assert_eq!(exact.len() - GOOD.len(), MAX_LINE_BYTES);
    assert_eq!(
        read("m.dat", &exact).unwrap().records.len(),
        3,
        "a line of exactly 64 KiB, its line break included, is read"
    );
    let over = exact.replacen("0.2 ", "0.2  ", 1);
    assert!(error("m.dat", &over).contains("line longer than 64 KiB"));
    // The fast path keeps the same limit: it reads the line of 64 KiB and leaves the
    // longer one to the streaming reader (which refuses it, above).
    let fast =
        |text: &str| read_fast(Format::Dat, text.as_bytes(), text.len() as u64).map(|r| r.len());
    assert_eq!((fast(&exact), fast(&over)), (Some(3), None));
    let bom = format!("\u{feff}{GOOD}");
    assert!(error("m.dat", &bom).contains("found `\\u{feff}0`"), "{}", error("m.dat", &bom));
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, GOOD.as_bytes())
        .with_max_records(1)
        .collect::<Result<Vec<_>, _>>()
        .unwrap_err();
    assert_eq!(e.to_string(), "m.dat:2: more than 1 records: split the mission");
    let nul = GOOD.replacen("3.0", "3.0\0", 1);
    assert!(error("m.dat", &nul).contains("found `3.0\\0`"), "{}", error("m.dat", &nul));
}

#[test]
fn bad_input_names_file_line_and_field() {
    assert_eq!(error("m.dat", ""), "m.dat: empty mission: expected at least one record");
    assert_eq!(error("m.dat", "0 1 2\n"), "m.dat:1: expected 16 fields, found 3");
    let bad = GOOD.replace("2.7", "2.7x");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a number, found `2.7x`");
    let bad = GOOD.replace("2.7", "NaN");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a finite number, found `NaN`");
    let bad = GOOD.replace("2.7", "inf");
    assert!(error("m.dat", &bad).contains("expected a finite number"));
    let bad = GOOD.replace("0.0 0\n", "0.0 2\n");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `gps_fix`: expected 0 or 1, found `2`");
    let bad = GOOD.replace("0.1 2.7", "-0.1 2.7");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `time`: time goes backwards: -0.1 after 0");
    let truncated = &GOOD[..GOOD.len() - 1];
    assert!(error("m.dat", truncated).starts_with("m.dat:2: truncated last line"));
    assert!(error("m.csv", GOOD).starts_with("m.csv:1: expected the header"));
    assert!(
        is_header(&FIELDS.join(" ,\t"))
            && is_header(&(FIELDS.join(",") + "\r"))
            && !is_header(&FIELDS[1..].join(","))
    );
    assert!(error("m.txt", GOOD).contains("unknown mission format"));
    let csv_bad = format!("{}\n1,2\n", FIELDS.join(","));
    assert_eq!(error("m.csv", &csv_bad), "m.csv:2: expected 16 fields, found 2");
    // One number too many, on the first line, in the middle, on the last.
    let lines: Vec<&str> = GOOD.lines().collect();
    for k in 0..lines.len() {
        let mut long: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        long[k] = format!("{} 7", long[k].trim_end());
        let text = long.join("\n") + "\n";
        assert_eq!(error("m.dat", &text), format!("m.dat:{}: expected 16 fields, found 17", k + 1));
    }
    let csv_long = format!("{}\n{}\n", FIELDS.join(","), vec!["0"; 17].join(","));
    assert_eq!(error("m.csv", &csv_long), "m.csv:2: expected 16 fields, found 17");
}

#[test]
fn ties_between_shortest_decimals_round_up_as_sbcl_prints_them() {
    // 290.578125 is exactly halfway between 290.57812 and 290.57813; the executed
    // original's traject.dat has the latter, and the C++ reads that decimal.
    #[allow(
        clippy::excessive_precision,
        reason = "the exact binary value, halfway between two shortest decimals"
    )]
    let r = MissionRecord::from_single([290.578125f32; 16]);
    assert_eq!(r.wide[0], 290.57813f64);
}

#[test]
fn constructors_agree_with_the_text() {
    let r = MissionRecord::from_single([0.1; 16].map(|x: f32| x * 3.0));
    assert_eq!(r.wide[0], "0.3".parse::<f64>().unwrap());
    let r = MissionRecord::from_wide([0.1; 16]);
    assert_eq!(r.single[0], 0.1f32);
}

/// A record's second reading is the text's: `from_wide`'s `single` the `f32` reading of each
/// double's shortest decimal, `from_single`'s `wide` the `f64` reading of each single's — on
/// random bit patterns of every magnitude, on `f32` midpoints and a step either side, and on
/// the edges (zero, subnormals, the range's ends, the non-finite).
#[test]
fn a_records_second_reading_is_its_decimals() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let mut buffer = String::new();
    let mut doubles = vec![0.0, -0.0, f64::MIN_POSITIVE, 1e-46, f64::MAX, f64::INFINITY, f64::NAN];
    let mut singles = vec![0.0, -0.0, f32::MIN_POSITIVE, 1e-45, f32::MAX, f32::INFINITY, f32::NAN];
    for _ in 0..200_000 {
        let x = f32::from_bits(rng.gen());
        singles.push(x);
        doubles.push(f64::from_bits(rng.gen()));
        if x.is_finite() {
            let midpoint = (f64::from(x) + f64::from(x.next_up())) / 2.0;
            doubles.extend([midpoint, midpoint.next_up(), midpoint.next_down(), f64::from(x)]);
        }
    }
    for chunk in doubles.chunks(16).filter(|c| c.len() == 16) {
        let record = MissionRecord::from_wide(chunk.try_into().unwrap());
        for (w, s) in record.wide.iter().zip(record.single) {
            let text: f32 = shortest_f64(*w, &mut buffer).parse().unwrap();
            assert!(text.to_bits() == s.to_bits() || (text.is_nan() && s.is_nan()), "{w:e}");
        }
    }
    for chunk in singles.chunks(16).filter(|c| c.len() == 16) {
        let record = MissionRecord::from_single(chunk.try_into().unwrap());
        for (s, w) in record.single.iter().zip(record.wide) {
            let text: f64 = shortest_f32(*s, &mut buffer).parse().unwrap();
            assert!(text.to_bits() == w.to_bits() || (text.is_nan() && w.is_nan()), "{s:e}");
        }
    }
}
