//! The wheel inputs of a simulation: one streamed road ([`RoadStream`]) per independent track,
//! or one coherent stream of every line ([`CoherentStream`]) on a coherent road, read by each
//! wheel of the track with its delay from a ring of the last heights, so that the memory is the
//! kernel and the wheelbase, whatever the duration.

use ridehold_road::{CoherentStream, RoadStream};

use crate::input::Track;
use crate::{CoherentTracks, ResponseError, RoadExcitation};

/// Where a track's heights come from: a synthesised stream, or a measured profile.
enum Source {
    Stream(Box<RoadStream>),
    Profile(std::vec::IntoIter<f64>),
}

impl Source {
    /// The next height \[m\]; a profile's callers take no more than it holds (its steps are
    /// counted from its length), and past its end it would read 0.
    fn next(&mut self) -> f64 {
        match self {
            Source::Stream(s) => s.next().unwrap_or(0.0),
            Source::Profile(p) => p.next().unwrap_or(0.0),
        }
    }
}

/// Every track's heights: one source each, or one coherent stream of all the lines.
enum Sources {
    Tracks(Vec<Source>),
    Lines(Box<CoherentStream>),
}

impl Sources {
    /// The next height of every track into `out`.
    fn next_into(&mut self, out: &mut [f64]) {
        match self {
            Sources::Tracks(s) => {
                for (o, s) in out.iter_mut().zip(s) {
                    *o = s.next();
                }
            }
            Sources::Lines(c) => c.next_into(out),
        }
    }
}

/// Heights $r_j(k\Delta t)$ of every wheel input at the current step and the next.
pub(super) struct WheelRoads {
    sources: Sources,
    /// The heights of one step, one per track.
    next: Vec<f64>,
    band: (f64, f64),
    /// Per track, the profile samples $[k, k + D + 1]$ at index $i \bmod (D + 2)$.
    rings: Vec<Vec<f64>>,
    /// Per input: its track and its delay in steps.
    inputs: Vec<(usize, usize)>,
    /// The longest delay $D$ in steps: the lead wheel reads sample $k + D$.
    lead: usize,
    /// The current step $k$.
    step: usize,
}

impl WheelRoads {
    /// Streams of `excitation`'s road over `band` \[cycle/m\] at the spacing $V\Delta t$, track
    /// `i` seeded `seed + i`, for the inputs of `tracks` and their delays; on a coherent road
    /// one stream of the lines of `coherent` (whose tracks `tracks` are).
    ///
    /// # Errors
    /// The road's ([`ridehold_road::RoadError`]).
    pub(super) fn new(
        excitation: &RoadExcitation,
        tracks: &[Track],
        coherent: Option<&CoherentTracks>,
        inputs: usize,
        band: (f64, f64),
        dt: f64,
        seed: u64,
    ) -> Result<Self, ResponseError> {
        let delays = delays(tracks, inputs, dt);
        let dx = excitation.speed() * dt;
        let (sources, band) = match coherent {
            Some(c) => {
                let lines = CoherentStream::new(
                    excitation.road(),
                    excitation.shape(),
                    c.coherence,
                    &c.lateral,
                    dx,
                    band,
                    seed,
                )?;
                let band = lines.band();
                (Sources::Lines(Box::new(lines)), band)
            }
            None => {
                let mut streams = Vec::with_capacity(tracks.len());
                for t in 0..tracks.len() {
                    let seed = seed.wrapping_add(t as u64);
                    let s = RoadStream::new(excitation.road(), excitation.shape(), dx, band, seed)?;
                    streams.push(Source::Stream(Box::new(s)));
                }
                let band = match &streams[0] {
                    Source::Stream(s) => s.band(),
                    Source::Profile(_) => band,
                };
                (Sources::Tracks(streams), band)
            }
        };
        Ok(Self::from_sources(sources, tracks.len(), band, delays))
    }

    /// Measured heights, one profile per track at the spacing $V\Delta t$, for the inputs of
    /// `tracks`; the band is the profile's, from its length to its Nyquist frequency.
    pub(super) fn measured(
        profiles: Vec<Vec<f64>>,
        tracks: &[Track],
        inputs: usize,
        dx: f64,
        dt: f64,
    ) -> Self {
        let delays = delays(tracks, inputs, dt);
        let length = profiles[0].len() as f64 * dx;
        let count = profiles.len();
        let sources = profiles
            .into_iter()
            .map(|p| Source::Profile(p.into_iter()))
            .collect();
        Self::from_sources(
            Sources::Tracks(sources),
            count,
            (1.0 / length, 0.5 / dx),
            delays,
        )
    }

    fn from_sources(
        mut sources: Sources,
        tracks: usize,
        band: (f64, f64),
        delays: Vec<(usize, usize)>,
    ) -> Self {
        let lead = delays.iter().map(|d| d.1).max().unwrap_or(0);
        let mut rings = vec![Vec::with_capacity(lead + 2); tracks];
        let mut next = vec![0.0; tracks];
        for _ in 0..lead + 2 {
            sources.next_into(&mut next);
            for (ring, &h) in rings.iter_mut().zip(&next) {
                ring.push(h);
            }
        }
        WheelRoads {
            sources,
            next,
            band,
            rings,
            inputs: delays,
            lead,
            step: 0,
        }
    }

    /// The band the roads hold \[cycle/m\].
    pub(super) fn band(&self) -> (f64, f64) {
        self.band
    }

    /// $r_j$ at step `k + ahead` (`ahead` 0 or 1).
    pub(super) fn height(&self, j: usize, ahead: usize) -> f64 {
        let (track, delay) = self.inputs[j];
        let ring = &self.rings[track];
        ring[(self.step + ahead + self.lead - delay) % ring.len()]
    }

    /// The inputs' road velocities $\dot r_j = (r_j(k+1) - r_j(k))/\Delta t$, constant over
    /// the step.
    pub(super) fn velocities(&self, dt: f64, u: &mut [f64]) {
        for (j, uj) in u.iter_mut().enumerate() {
            *uj = (self.height(j, 1) - self.height(j, 0)) / dt;
        }
    }

    /// Moves to the next step: sample $k + D + 2$ of every track replaces sample $k$.
    pub(super) fn advance(&mut self) {
        self.sources.next_into(&mut self.next);
        for (ring, &h) in self.rings.iter_mut().zip(&self.next) {
            let len = ring.len();
            ring[self.step % len] = h;
        }
        self.step += 1;
    }
}

/// Per input: its track and its delay in whole steps.
fn delays(tracks: &[Track], inputs: usize, dt: f64) -> Vec<(usize, usize)> {
    let mut delays = vec![(0usize, 0usize); inputs];
    for (t, track) in tracks.iter().enumerate() {
        for &(j, delay) in track {
            delays[j] = (t, (delay / dt).round() as usize);
        }
    }
    delays
}
