//! NMEA 0183 logs as a source format: each sentence type becomes a table whose columns a
//! mapping names as `TYPE.field` (e.g. `GGA.latitude`, `VHW.speed_knots`).
//!
//! Sentences are parsed by the `nmea` crate (GGA, RMC, VTG, HDT, VHW) and, as it has no HDG,
//! HDG by hand. Every checksum is verified first: a sentence with a bad or missing checksum is
//! dropped and counted, never read. Time is the sentence's UTC field on the RMC date (a log
//! without RMC is taken as time of day, a day added where it wraps), sentences without a time
//! (VTG, HDT, HDG, VHW) take the time of the last timed sentence; or, with `time_column =
//! "receive"`, every sentence takes the number that leads its line (a logger's receive time).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context};
use chrono::{Datelike, NaiveDate, NaiveTime, Timelike};

use super::column::Column;

/// One decoded sentence: its time, line and named fields.
#[derive(Debug, Clone)]
struct Sentence {
    time: f64,
    line: u64,
    fields: Vec<(&'static str, f64)>,
}

/// A decoded log: the sentences by type, and what was dropped.
#[derive(Debug, Default)]
pub struct NmeaLog {
    file: String,
    sentences: BTreeMap<String, Vec<Sentence>>,
    /// Sentences dropped: bad or missing checksum.
    pub bad_checksum: usize,
    /// Sentences dropped: unreadable fields, or no time known yet.
    pub unreadable: usize,
    /// Sentence types present but not decoded (GSV, GSA, ...), by type.
    pub ignored: BTreeMap<String, usize>,
    /// Dropped sentences (bad checksum, unreadable) by the type their address names.
    dropped_by_type: BTreeMap<String, usize>,
}

/// XOR of the bytes between `$` and `*`, against the two hex digits after `*`.
pub fn checksum_ok(sentence: &str) -> bool {
    let Some(body) = sentence.strip_prefix('$').or_else(|| sentence.strip_prefix('!')) else {
        return false;
    };
    let Some((data, sum)) = body.split_once('*') else { return false };
    let Ok(expected) = u8::from_str_radix(sum.trim_end(), 16) else { return false };
    sum.trim_end().len() == 2 && data.bytes().fold(0u8, |a, b| a ^ b) == expected
}

fn seconds_of_day(t: NaiveTime) -> f64 {
    t.num_seconds_from_midnight() as f64 + t.nanosecond() as f64 * 1e-9
}

fn days(d: NaiveDate) -> f64 {
    d.num_days_from_ce() as f64
}

/// The numbered quality of a GGA fix (0 invalid, 1 GPS, 2 DGPS, ... 8 simulation).
fn gga_quality(fix: Option<nmea::sentences::FixType>) -> Option<f64> {
    use nmea::sentences::FixType::*;
    Some(match fix? {
        Invalid => 0.0,
        Gps => 1.0,
        DGps => 2.0,
        Pps => 3.0,
        Rtk => 4.0,
        FloatRtk => 5.0,
        Estimated => 6.0,
        Manual => 7.0,
        Simulation => 8.0,
    })
}

/// What one sentence says: its UTC time and date when it has them, and its fields.
struct Decoded {
    time_of_day: Option<f64>,
    date: Option<f64>,
    fields: Vec<(&'static str, Option<f64>)>,
}

fn decode(kind: &str, sentence: &str) -> Option<Decoded> {
    use nmea::ParseResult as P;
    let f = |x: Option<f32>| x.map(f64::from);
    if kind == "HDG" {
        return decode_hdg(sentence);
    }
    let parsed = nmea::parse_str(sentence).ok()?;
    Some(match parsed {
        P::GGA(g) => Decoded {
            time_of_day: g.fix_time.map(seconds_of_day),
            date: None,
            fields: vec![
                ("latitude", g.latitude),
                ("longitude", g.longitude),
                ("quality", gga_quality(g.fix_type)),
                ("hdop", f(g.hdop)),
                ("satellites", g.fix_satellites.map(f64::from)),
            ],
        },
        P::RMC(r) => Decoded {
            time_of_day: r.fix_time.map(seconds_of_day),
            date: r.fix_date.map(days),
            fields: vec![
                ("latitude", r.lat),
                ("longitude", r.lon),
                (
                    "status",
                    Some(if r.status_of_fix == nmea::sentences::rmc::RmcStatusOfFix::Invalid {
                        0.0
                    } else {
                        1.0
                    }),
                ),
                ("speed_knots", f(r.speed_over_ground)),
                ("course_deg", f(r.true_course)),
            ],
        },
        P::VTG(v) => Decoded {
            time_of_day: None,
            date: None,
            fields: vec![("speed_knots", f(v.speed_over_ground)), ("course_deg", f(v.true_course))],
        },
        P::HDT(h) => {
            Decoded { time_of_day: None, date: None, fields: vec![("heading_deg", f(h.heading))] }
        }
        P::VHW(v) => Decoded {
            time_of_day: None,
            date: None,
            fields: vec![
                ("speed_knots", v.relative_speed_knots),
                ("heading_true_deg", v.heading_true),
                ("heading_magnetic_deg", v.heading_magnetic),
            ],
        },
        _ => return None,
    })
}

/// `$--HDG,heading,deviation,E/W,variation,E/W*hh`: the magnetic sensor heading, its
/// deviation and the variation (east positive); `true_heading_deg` adds both.
fn decode_hdg(sentence: &str) -> Option<Decoded> {
    let data = sentence.split_once('*')?.0;
    let parts: Vec<&str> = data.split(',').collect();
    if parts.len() < 6 {
        return None;
    }
    let heading: f64 = parts[1].parse().ok()?;
    let signed = |value: &str, side: &str| -> Option<Option<f64>> {
        if value.is_empty() {
            return Some(None);
        }
        let v: f64 = value.parse().ok()?;
        match side {
            "E" => Some(Some(v)),
            "W" => Some(Some(-v)),
            _ => None,
        }
    };
    let deviation = signed(parts[2], parts[3])?;
    let variation = signed(parts[4], parts[5])?;
    let true_heading = heading + deviation.unwrap_or(0.0) + variation?;
    Some(Decoded {
        time_of_day: None,
        date: None,
        fields: vec![
            ("heading_deg", Some(heading)),
            ("deviation_deg", deviation),
            ("variation_deg", variation),
            ("true_heading_deg", Some(true_heading)),
        ],
    })
}

/// The sentence type of `$GPGGA,...` (the three letters after the two-letter talker).
fn sentence_type(sentence: &str) -> Option<&str> {
    let address = sentence.get(1..)?.split(',').next()?;
    (address.len() == 5 && address.is_ascii()).then(|| &address[2..])
}

const DECODED: [&str; 6] = ["GGA", "RMC", "VTG", "HDT", "HDG", "VHW"];

impl NmeaLog {
    /// Decodes the log. `receive` is the scale (seconds per unit) of a leading receive-time
    /// column, when the log has one and the mapping asks for it.
    pub fn read(path: &Path, receive: Option<f64>) -> anyhow::Result<NmeaLog> {
        let p = path.display().to_string();
        let text = crate::io::bounded::read(path, crate::io::bounded::LARGE)?;
        let text = std::str::from_utf8(&text).map_err(|e| {
            let line = text[..e.valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
            anyhow::anyhow!("{p}:{line}: not UTF-8 text (an NMEA log is ASCII)")
        })?;
        let mut log = NmeaLog { file: p.clone(), ..Default::default() };
        let mut clock = SentenceClock {
            date: if receive.is_none() { first_rmc_date(text) } else { None },
            ..Default::default()
        };
        let mut previous = f64::NEG_INFINITY;
        for (i, raw) in text.lines().enumerate() {
            let line = i as u64 + 1;
            let Some((lead, sentence, kind, decoded)) = log.decodable(raw.trim()) else { continue };
            let time = match receive {
                Some(scale) => Some(
                    receive_time(lead, scale).map_err(|e| anyhow::anyhow!("{p}:{line}: {e}"))?,
                ),
                None => clock.time(&decoded),
            };
            let Some(time) = time else {
                log.unreadable += 1;
                log.drop(sentence);
                continue;
            };
            if time < previous && receive.is_some() {
                bail!("{p}:{line}: the receive time goes backwards ({time} after {previous})");
            }
            previous = previous.max(time);
            let fields =
                decoded.fields.into_iter().filter_map(|(name, v)| Some((name, v?))).collect();
            log.sentences.entry(kind.to_string()).or_default().push(Sentence {
                time,
                line,
                fields,
            });
        }
        Ok(log)
    }

    /// The sentence of one (trimmed) line if it is one of those decoded: what precedes it, the
    /// sentence, its type and its fields. Any other line is counted (unreadable, a bad
    /// checksum, a type not decoded) and gives `None`.
    fn decodable<'a>(&mut self, raw: &'a str) -> Option<(&'a str, &'a str, &'a str, Decoded)> {
        if raw.is_empty() {
            return None;
        }
        let Some(start) = raw.find(['$', '!']) else {
            self.unreadable += 1;
            return None;
        };
        let (lead, sentence) = raw.split_at(start);
        if !checksum_ok(sentence) {
            self.bad_checksum += 1;
            self.drop(sentence);
            return None;
        }
        let Some(kind) = sentence_type(sentence) else {
            self.unreadable += 1;
            return None;
        };
        if !DECODED.contains(&kind) {
            *self.ignored.entry(kind.to_string()).or_default() += 1;
            return None;
        }
        let Some(decoded) = decode(kind, sentence) else {
            self.unreadable += 1;
            self.drop(sentence);
            return None;
        };
        Some((lead, sentence, kind, decoded))
    }

    fn drop(&mut self, sentence: &str) {
        if let Some(kind) = sentence_type(sentence) {
            *self.dropped_by_type.entry(kind.to_string()).or_default() += 1;
        }
    }

    /// The named columns (`TYPE.field`, all of one type) as time series; a sentence that
    /// lacks one of them (an empty field) is dropped and counted.
    pub fn columns(&self, names: &[&str]) -> anyhow::Result<Vec<Column>> {
        let (kind, fields) = self.sentence_fields(names)?;
        let sentences = self.sentences.get(kind).map(Vec::as_slice).unwrap_or(&[]);
        let dropped = self.dropped_by_type.get(kind).copied().unwrap_or(0);
        let mut out: Vec<Column> = names
            .iter()
            .map(|n| Column {
                file: self.file.clone(),
                name: n.to_string(),
                times: vec![],
                values: vec![],
                lines: vec![],
                dropped,
            })
            .collect();
        for s in sentences {
            let values: Option<Vec<f64>> = fields
                .iter()
                .map(|f| s.fields.iter().find(|(n, _)| n == f).map(|(_, v)| *v))
                .collect();
            match values {
                Some(values) => {
                    for (c, v) in out.iter_mut().zip(values) {
                        c.times.push(s.time);
                        c.values.push(v);
                        c.lines.push(s.line);
                    }
                }
                None => out.iter_mut().for_each(|c| c.dropped += 1),
            }
        }
        anyhow::ensure!(
            !sentences.is_empty(),
            "{}: no readable {kind} sentence (bad checksums dropped: {}, unreadable: {})",
            self.file,
            self.bad_checksum,
            self.unreadable
        );
        Ok(out)
    }

    /// The one sentence type and its fields that `names` (`TYPE.field`) name.
    fn sentence_fields<'n>(&self, names: &[&'n str]) -> anyhow::Result<(&'n str, Vec<&'n str>)> {
        let mut kind = None;
        let mut fields = vec![];
        for name in names {
            let Some((k, field)) = name.split_once('.') else {
                bail!("mapping: column `{name}` of the NMEA log {}: expected TYPE.field, e.g. GGA.latitude", self.file);
            };
            anyhow::ensure!(
                DECODED.contains(&k),
                "mapping: column `{name}`: sentence type {k} is not decoded; expected one of {}",
                DECODED.join(", ")
            );
            anyhow::ensure!(
                kind.is_none_or(|x| x == k),
                "mapping: columns {names:?} of one stream must come from one sentence type"
            );
            kind = Some(k);
            fields.push(field);
        }
        let kind = kind.context("mapping: no columns")?;
        let known = self.known_fields(kind);
        for field in &fields {
            if !known.is_empty() && !known.contains(field) {
                bail!(
                    "mapping: {kind} has no field `{field}`; its fields are {}",
                    known.join(", ")
                );
            }
        }
        Ok((kind, fields))
    }

    fn known_fields(&self, kind: &str) -> Vec<&'static str> {
        match kind {
            "GGA" => vec!["latitude", "longitude", "quality", "hdop", "satellites"],
            "RMC" => vec!["latitude", "longitude", "status", "speed_knots", "course_deg"],
            "VTG" => vec!["speed_knots", "course_deg"],
            "HDT" => vec!["heading_deg"],
            "HDG" => vec!["heading_deg", "deviation_deg", "variation_deg", "true_heading_deg"],
            "VHW" => vec!["speed_knots", "heading_true_deg", "heading_magnetic_deg"],
            _ => vec![],
        }
    }

    /// Total sentences dropped (bad checksum or unreadable).
    pub fn dropped(&self) -> usize {
        self.bad_checksum + self.unreadable
    }
}

/// The time of each sentence from the log's own clock: the date of the latest RMC (or the
/// first one, for the sentences before it), the time of day, and a day passed when the time
/// of day falls back by more than 12 h in a log without dates.
#[derive(Default)]
struct SentenceClock {
    date: Option<f64>,
    last_time_of_day: Option<f64>,
    clock: Option<f64>,
}

impl SentenceClock {
    fn time(&mut self, decoded: &Decoded) -> Option<f64> {
        if decoded.date.is_some() {
            self.date = decoded.date;
        }
        if let Some(tod) = decoded.time_of_day {
            if self.date.is_none()
                && self.last_time_of_day.is_some_and(|last| tod + 43_200.0 < last)
            {
                // No date in the log: a day has passed.
                self.clock = self.clock.map(|c| c + 86_400.0);
            }
            let day = self
                .date
                .map(|d| d * 86_400.0)
                .unwrap_or(self.clock.map(|c| (c / 86_400.0).floor() * 86_400.0).unwrap_or(0.0));
            self.last_time_of_day = Some(tod);
            self.clock = Some(day + tod);
        }
        self.clock
    }
}

/// A logger's receive time written before the sentence (`1234.5,$GPGGA…`), scaled to seconds.
fn receive_time(lead: &str, scale: f64) -> anyhow::Result<f64> {
    let lead = lead.trim().trim_end_matches([',', ';']).trim();
    match lead.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t * scale),
        _ => bail!("expected a receive time before the sentence, found `{lead}`"),
    }
}

/// The date of the first RMC with a valid checksum and date, in days.
fn first_rmc_date(text: &str) -> Option<f64> {
    text.lines()
        .filter_map(|l| l.find('$').map(|i| &l[i..]))
        .map(str::trim)
        .filter(|s| sentence_type(s) == Some("RMC") && checksum_ok(s))
        .find_map(|s| decode("RMC", s)?.date)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Appends a correct checksum.
    fn sentence(body: &str) -> String {
        format!("${body}*{:02X}", body.bytes().fold(0u8, |a, b| a ^ b))
    }

    #[test]
    fn checksums_by_hand() {
        // The NMEA standard's own example GGA.
        assert!(checksum_ok(
            "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76"
        ));
        assert!(!checksum_ok(
            "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*77"
        ));
        assert!(!checksum_ok(
            "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"
        ));
        assert!(checksum_ok(&sentence("GPHDT,123.4,T")));
        assert!(!checksum_ok("GPHDT,123.4,T*00"), "no leading $");
    }

    #[test]
    fn a_log_decodes_with_utc_times_and_drops_bad_sentences() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("marine.nmea");
        let lines = [
            sentence("GPRMC,120000.00,A,5000.0000,N,00100.0000,W,5.0,90.0,150626,,,A"),
            sentence("GPGGA,120000.00,5000.0000,N,00100.0000,W,1,08,0.9,10.0,M,45.0,M,,"),
            sentence("HEHDT,91.5,T"),
            sentence("HCHDG,80.0,1.5,E,10.0,E"),
            sentence("VWVHW,,T,,M,4.8,N,8.9,K"),
            "$GPGGA,120001.00,5000.0010,N,00100.0000,W,1,08,0.9,10.0,M,45.0,M,,*00".to_string(),
            sentence("GPGSV,1,1,01,01,40,083,46"),
            sentence("GPGGA,120001.00,5000.0010,N,00100.0000,W,1,08,0.9,10.0,M,45.0,M,,"),
        ];
        std::fs::write(&path, lines.join("\r\n")).unwrap();
        let log = NmeaLog::read(&path, None).unwrap();
        assert_eq!(log.bad_checksum, 1, "the line with *00");
        assert_eq!(log.ignored.get("GSV"), Some(&1));
        let gga = log.columns(&["GGA.latitude", "GGA.longitude", "GGA.quality"]).unwrap();
        assert_eq!(gga[0].times.len(), 2);
        assert_eq!(gga[0].times[1] - gga[0].times[0], 1.0);
        assert_eq!(gga[0].lines, vec![2, 8]);
        assert_abs_diff_eq!(gga[0].values[1], (50.0 + 0.001 / 60.0), epsilon = 1e-9);
        assert_eq!(gga[1].values[0], -1.0);
        assert_eq!(gga[2].values[0], 1.0);
        // 2026-06-15 12:00:00 UTC.
        let expected = NaiveDate::from_ymd_opt(2026, 6, 15).unwrap().num_days_from_ce() as f64
            * 86_400.0
            + 43_200.0;
        assert_eq!(gga[0].times[0], expected);
        let hdg = log.columns(&["HDG.true_heading_deg"]).unwrap();
        assert_eq!(hdg[0].values, vec![91.5], "80 + 1.5 E deviation + 10 E variation");
        assert_eq!(hdg[0].times, vec![expected], "untimed sentences take the last UTC time");
        let vhw = log.columns(&["VHW.speed_knots"]).unwrap();
        assert_eq!(vhw[0].values, vec![4.8]);
        assert!(log.columns(&["GGA.colour"]).unwrap_err().to_string().contains("no field"));
        assert!(log.columns(&["GGA.latitude", "RMC.longitude"]).is_err());
    }

    #[test]
    fn a_leading_receive_time_clocks_every_sentence() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.txt");
        std::fs::write(
            &path,
            format!("1000,{}\n1500,{}\n", sentence("HEHDT,10.0,T"), sentence("HEHDT,12.0,T")),
        )
        .unwrap();
        let log = NmeaLog::read(&path, Some(1e-3)).unwrap();
        let hdt = log.columns(&["HDT.heading_deg"]).unwrap();
        assert_eq!(hdt[0].times, vec![1.0, 1.5]);
        std::fs::write(&path, format!("{}\n", sentence("HEHDT,10.0,T"))).unwrap();
        assert!(NmeaLog::read(&path, Some(1.0))
            .unwrap_err()
            .to_string()
            .contains(":1: expected a receive time"));
    }
}
