pub mod integrate;
