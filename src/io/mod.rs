//! LAMMPS file formats, read and written: `dump custom`, `dump local`, `fix ave/time`,
//! `fix ave/chunk` and the thermo tables of `log.lammps`.
