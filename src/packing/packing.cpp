namespace grainlab::packing {}
