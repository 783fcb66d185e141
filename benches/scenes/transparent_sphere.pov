// The transparent sphere over a floor of red and yellow tiles (scenes/transparent_sphere.toml in
// POV-Ray 3.7 terms, written by hand after four_orbs_lit.pov's rules: light colour = ls/pi,
// phong = ks*pi, ambient = ka with ambient_light = the ambient ls, max_trace_level = depth + 1).
//
// The book's Transparent (Suffern ch. 27) in POV-Ray:
//   ka, kd (0, 0)     -> finish { ambient 0 diffuse 0 }
//   ks, exp (0.5, 2000) -> phong 0.5*pi phong_size 2000 (POV's phong is not scaled by the pigment's
//                        transparency, so it stays as large as whitted's)
//   kr, cr (0.1, white) -> finish { reflection { rgb 0.1 } }, traced at every hit that refracts
//   kt (0.9)          -> pigment { rgbt <1, 1, 1, 0.9> }: the transmitted ray weighted by 0.9
//   ior (1.5)         -> interior { ior 1.5 }: POV tracks entering and leaving as whitted does
//   total internal reflection: POV traces the one mirrored ray at full weight and skips the kr
//                        ray, which is whitted's "the whole reflected ray" (in a lone sphere a
//                        ray meets the surface from inside at the angle it went in, so it never
//                        happens here: both count as many reflected rays as refracted ones)
// What differs, and why the work per pixel stays the same:
//   - whitted scales the transmitted radiance by kt/eta^2 at each crossing (1/1.5^2 going in,
//     1.5^2 coming out), POV by kt. Through the closed sphere the two agree (kt^2 = 0.81 on every
//     path that enters and leaves); only the highlights seen on the inner surface (whitted: 1/2.25
//     of POV's) and the few paths cut inside by the depth limit differ. Weights change, rays do not:
//     each glass hit spawns one reflected and one transmitted ray (one ray at total internal
//     reflection) in both, to the same depth (max_depth 8 = max_trace_level 9), with adc_bailout 0
//     so POV prunes no ray whitted traces.
//   - whitted's transparent objects cast opaque shadows (the book's shadow rays ignore materials);
//     POV's let light through, filtered. With OpaqueShadows = 1 (the default) the glass is
//     no_shadow and an invisible twin (no_image no_reflection: shadow rays alone see it) casts the
//     shadow, so the shadow is whitted's and each shadow ray stops at its first hit, as whitted's
//     does. Declare=OpaqueShadows=0 gives POV's own filtered shadows (its shadow rays then go on
//     through the sphere, two more hits each).
//   - POV's phong lacks the book's (n.wi) factor; POV clamps each channel at 1 where whitted's
//     max_to_one scales the pixel (the highlight and the bright rim).
//   - the tiles are the same 72 triangles whitted makes of the 36 rectangles, as one mesh.
#version 3.7;
#ifndef (MaxTrace) #declare MaxTrace = 9; #end     // = Whitted max_depth + 1
#ifndef (Adc) #declare Adc = 0; #end               // 0 disables adaptive depth control; POV default is 1/255
#ifndef (OpaqueShadows) #declare OpaqueShadows = 1; #end  // 1: whitted's opaque glass shadows
global_settings { assumed_gamma 1.0 max_trace_level MaxTrace
  #if (Adc >= 0) adc_bailout Adc #end   // Adc < 0 -> keep POV's default adc_bailout
  ambient_light rgb <0.4, 0.4, 0.4> }
background { rgb <0.55, 0.7, 0.9> }
// whitted's fov is vertical (40 degrees) and keeps the view plane's height at any size; POV's
// angle is horizontal, so it is derived from the image's aspect ratio.
#declare Aspect = image_width / image_height;
camera { perspective location <0, 3.2, 9> sky <0, 1, 0> right -x*Aspect up y look_at <0, 1.2, 0>
  angle degrees(2 * atan(Aspect * tan(radians(40 / 2)))) }
light_source { <6, 12, 8> color rgb <0.795775, 0.795775, 0.795775> }  // ls 2.5, shadows

#declare T_red = texture { pigment { rgb <0.8, 0.15, 0.1> } finish { ambient 0.3 diffuse 0.7 } }
#declare T_yellow = texture { pigment { rgb <0.9, 0.8, 0.2> } finish { ambient 0.3 diffuse 0.7 } }
#declare T_glass = texture { pigment { rgbt <1, 1, 1, 0.9> }
  finish { ambient 0 diffuse 0 phong 1.570796 phong_size 2000 reflection { rgb <0.1, 0.1, 0.1> } } }

// Tiles 2 x 2 from (-6, -6) to (6, 6), red where the column and row add up to an even number;
// each rectangle (p0, a = 2z, b = 2x) as whitted's two triangles (p0, p0+a, p0+a+b), (p0, p0+a+b, p0+b).
mesh {
  #declare I = 0;
  #while (I < 6)
    #declare J = 0;
    #while (J < 6)
      #declare P0 = <-6 + 2 * I, 0, -6 + 2 * J>;
      #declare T = texture { #if (mod(I + J, 2) = 0) T_red #else T_yellow #end }
      triangle { P0, P0 + <0, 0, 2>, P0 + <2, 0, 2> texture { T } }
      triangle { P0, P0 + <2, 0, 2>, P0 + <2, 0, 0> texture { T } }
      #declare J = J + 1;
    #end
    #declare I = I + 1;
  #end
}

#declare Glass_shape = sphere { <0, 1.3, 0>, 1.3 }
object { Glass_shape texture { T_glass } interior { ior 1.5 } #if (OpaqueShadows) no_shadow #end }
#if (OpaqueShadows)
  object { Glass_shape pigment { rgb 0 } no_image no_reflection }  // the glass's opaque shadow
#end
