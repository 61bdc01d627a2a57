//! Materials: shaders that turn interpolated attributes into colours
//! (texture tables, 3-D arrays, solid textures, sphere mapping).
