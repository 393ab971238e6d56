//! Port of postnav.h and postnav.cpp (E. Bachmann, D. Gay, modified by R. Steven), thesis
//! Appendix C.C–D: the navigator, which combines GPS fixes and the INS and writes the
//! position script file `postScrp`.

use std::io::Write;

use crate::cpp_runtime::{format_g, Istream};
use crate::postins::{read_sample, Ins, Variant};
use crate::toetypes::{Boolean, Grid, LatLongPosition, StampedSample};

/// What the last `navPosit` did; the originals' instrumentation build dumped the same
/// (type, insOk, reread) after every call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavStep {
    /// A GPS record: `correctPosition` only.
    Gps,
    /// `insPosition` returned TRUE.
    Ins,
    /// `insPosition` took the inclination-error return (FALSE, ignored by `navPosit`).
    InclinationError,
}

/// Port of `class navigator` (postnav.h). The script file and the input file are handed in
/// rather than opened by name; `None` for the script discards it without formatting.
pub struct Navigator<'a> {
    /// INS object instance.
    pub ins1: Ins,
    /// Position script file (`postScrp`).
    pub position_data: Option<&'a mut dyn Write>,
    /// Post processing read file.
    pub input_file: &'a mut dyn Istream,
    /// stores origin, normally (0, 0)
    pub origin: LatLongPosition,
    /// Tracks elapsed time for output to script file (QUIRK(C9b): a `float`).
    pub elapsed_time: f32,
    /// `static int fixCount` of `navPosit`.
    pub fix_count: i32,
    /// QUIRK(C9): `stampedSample newSample` is a local of `navPosit`, never initialized. In the
    /// executed original the read past the end of file failed, left it as the previous call
    /// had, and that stale sample was processed again. The port keeps the slot between calls
    /// to reproduce exactly that, and reports it in `read_past_end`.
    pub new_sample: StampedSample,
    /// The last call's step, for instrumentation.
    pub last_step: Option<NavStep>,
    /// Not a member: the time of the record `insSetUp` consumed, until `navPosit` runs.
    pub set_up_time: Option<f64>,
    /// True once a `navPosit` read ran past the end of the input (undefined behaviour in
    /// the original; see `new_sample`).
    pub read_past_end: bool,
}

impl<'a> Navigator<'a> {
    /// Port of `navigator(char* dataFile)`: opens script and data files.
    pub fn new(
        input_file: &'a mut dyn Istream,
        position_data: Option<&'a mut dyn Write>,
        variant: Variant,
    ) -> Self {
        Navigator {
            ins1: Ins::new(variant),
            position_data,
            input_file,
            origin: LatLongPosition::default(),
            elapsed_time: 0.0,
            fix_count: 0,
            new_sample: StampedSample::default(),
            last_step: None,
            set_up_time: None,
            read_past_end: false,
        }
    }

    /// The time of the record last read (the set-up record's after `initializeNavigator`).
    pub fn new_sample_time(&self) -> f64 {
        self.set_up_time.unwrap_or(self.new_sample.time)
    }

    /// Port of `Boolean navigator::navPosit(latLongPosition& navPosition)`: reads one record;
    /// a GPS record corrects the INS, any other is integrated; writes the script line.
    ///
    /// QUIRK(C7): on a GPS record only `correctPosition` runs: its IMU data is skipped and
    /// `lastTime` is not advanced, so the next record integrates over the gap.
    /// QUIRK(C8b): after `insPosition` the script gets `sample[0]`, `sample[1]`, which hold the
    /// posture — or, when the inclination-error return was taken, the record's accelerations.
    /// QUIRK(C9): `eof()` is tested before reading, so one read past the last line happens.
    pub fn nav_posit(
        &mut self,
        nav_position: &mut LatLongPosition,
        cerr: &mut dyn Write,
    ) -> Boolean {
        let mut position = Grid::default(); // to pass position to ins::correctposition

        if self.input_file.eof() {
            return false;
        }
        self.set_up_time = None;
        read_sample(self.input_file, &mut self.new_sample);
        if self.input_file.fail() {
            self.read_past_end = true;
        }

        if self.new_sample.gps_fix == 1 {
            // prepare position to pass to ins::correctposition and writeScriptPosit
            position.north = self.new_sample.sample[8];
            position.east = self.new_sample.sample[9];
            position.depth = 0.0;
            // Update time for output to file
            self.elapsed_time = self.new_sample.time as f32;
            // Write new position to file
            self.fix_count += 1;
            self.write_script_posit(self.fix_count, &position, 'G');
            // Pass GPS position to INS object for navigation corrections.
            self.ins1.correct_position(&position, self.new_sample.time);
            // Update navPosition
            nav_position.latitude = position.north;
            nav_position.longitude = position.east;
            self.last_step = Some(NavStep::Gps);
            true
        } else {
            // GPSfix == 0
            let ins_flag = self.ins1.ins_position(&mut self.new_sample, cerr);
            self.last_step = Some(if ins_flag {
                NavStep::Ins
            } else {
                NavStep::InclinationError
            });
            // Update time for output to file
            self.elapsed_time = self.new_sample.time as f32;
            //Write new position to script file
            position.north = self.new_sample.sample[0];
            position.east = self.new_sample.sample[1];
            position.depth = 0.0;
            self.fix_count += 1;
            self.write_script_posit(self.fix_count, &position, 'I');
            nav_position.latitude = position.north;
            nav_position.longitude = position.east;
            true
        }
    }

    /// Port of `void navigator::writeScriptPosit(int fixNumber, const grid& posit, char
    /// fixType)`: fix number, position, type of fix and elapsed time, in the stream's default
    /// format (QUIRK(C9b): 6 significant digits; the `float` time printed as a double).
    pub fn write_script_posit(&mut self, fix_number: i32, posit: &Grid, fix_type: char) {
        if let Some(out) = self.position_data.as_mut() {
            let _ = writeln!(
                out,
                "{} {} {} {} {}",
                fix_number,
                format_g(posit.north),
                format_g(posit.east),
                fix_type,
                format_g(self.elapsed_time as f64)
            );
        }
    }

    /// Port of `latLongPosition navigator::initializeNavigator()`: the origin (0, 0) as fix 0,
    /// then `insSetUp` on the first record.
    pub fn initialize_navigator(&mut self, cout: &mut dyn Write) -> LatLongPosition {
        let origin_fix_num = 0;
        // Set the origin to 0, 0
        let origin = Grid {
            north: 0.0,
            east: 0.0,
            depth: 0.0,
        };

        self.write_script_posit(origin_fix_num, &origin, 'G');

        let tmp_position = LatLongPosition {
            latitude: origin.north,
            longitude: origin.east,
        };

        let set_up_sample = self.ins1.ins_set_up(self.input_file, cout);
        self.set_up_time = Some(set_up_sample.time);
        //Return the initial position to the caller.
        tmp_position
    }
}
