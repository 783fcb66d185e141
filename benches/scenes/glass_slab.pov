// The glass slab (a box 3 x 2 x 0.5 turned 30 degrees about y) before a wall of blue and white
// tiles on a grey floor (scenes/glass_slab.toml in POV-Ray 3.7 terms, written by hand after
// four_orbs_lit.pov's rules: light colour = ls/pi, phong = ks*pi, ambient = ka with
// ambient_light = the ambient ls, max_trace_level = depth + 1).
//
// The book's Transparent (Suffern ch. 27; the scene's glass takes whitted's defaults, the book's
// glass) in POV-Ray:
//   ka, kd (0, 0)     -> finish { ambient 0 diffuse 0 }
//   ks, exp (0.5, 2000) -> phong 0.5*pi phong_size 2000 (POV's phong is not scaled by the pigment's
//                        transparency, so it stays as large as whitted's)
//   kr, cr (0.1, white) -> finish { reflection { rgb 0.1 } }, traced at every hit that refracts
//   kt (0.9)          -> pigment { rgbt <1, 1, 1, 0.9> }: the transmitted ray weighted by 0.9
//   ior (1.5)         -> interior { ior 1.5 }: POV tracks entering and leaving as whitted does
//   total internal reflection (inside the slab, at its narrow faces): POV traces the one mirrored
//                        ray at full weight and skips the kr ray, which is whitted's "the whole
//                        reflected ray"
// What differs, and why the work per pixel stays the same:
//   - whitted scales the transmitted radiance by kt/eta^2 at each crossing (1/1.5^2 going in,
//     1.5^2 coming out), POV by kt. Through the closed box the two agree (kt^2 = 0.81 on every
//     path that enters and leaves); only the highlights seen on the inner faces (whitted: 1/2.25
//     of POV's) and the paths cut inside by the depth limit differ. Weights change, rays do not:
//     each glass hit spawns one reflected and one transmitted ray (one ray at total internal
//     reflection) in both, to the same depth (max_depth 8 = max_trace_level 9), with adc_bailout 0
//     so POV prunes no ray whitted traces.
//   - whitted's transparent objects cast opaque shadows (the book's shadow rays ignore materials);
//     POV's let light through, filtered. With OpaqueShadows = 1 (the default) the glass is
//     no_shadow and an invisible twin (no_image no_reflection: shadow rays alone see it) casts the
//     shadow, so the shadow is whitted's and each shadow ray stops at its first hit, as whitted's
//     does. Declare=OpaqueShadows=0 gives POV's own filtered shadows (its shadow rays then go on
//     through the slab, two more hits each).
//   - the slab is POV's box primitive (with the same rotate-then-translate), where whitted
//     intersects the 12 triangles it tessellates the box into: the same surface, and no more
//     work for POV. POV's phong lacks the book's (n.wi) factor; POV clamps each channel at 1
//     where whitted's max_to_one scales the pixel.
//   - the wall is the same 64 triangles whitted makes of the 32 rectangles, as one mesh.
#version 3.7;
#ifndef (MaxTrace) #declare MaxTrace = 9; #end     // = Whitted max_depth + 1
#ifndef (Adc) #declare Adc = 0; #end               // 0 disables adaptive depth control; POV default is 1/255
#ifndef (OpaqueShadows) #declare OpaqueShadows = 1; #end  // 1: whitted's opaque glass shadows
global_settings { assumed_gamma 1.0 max_trace_level MaxTrace
  #if (Adc >= 0) adc_bailout Adc #end   // Adc < 0 -> keep POV's default adc_bailout
  ambient_light rgb <0.4, 0.4, 0.4> }
background { rgb <0.1, 0.1, 0.12> }
// whitted's fov is vertical (45 degrees) and keeps the view plane's height at any size; POV's
// angle is horizontal, so it is derived from the image's aspect ratio.
#declare Aspect = image_width / image_height;
camera { perspective location <0, 2, 8> sky <0, 1, 0> right -x*Aspect up y look_at <0, 1.2, 0>
  angle degrees(2 * atan(Aspect * tan(radians(45 / 2)))) }
light_source { <-4, 8, 8> color rgb <0.795775, 0.795775, 0.795775> }  // ls 2.5, shadows

#declare T_floor = texture { pigment { rgb <0.6, 0.6, 0.6> } finish { ambient 0.3 diffuse 0.6 } }
#declare T_blue = texture { pigment { rgb <0.15, 0.3, 0.85> } finish { ambient 0.3 diffuse 0.7 } }
#declare T_white = texture { pigment { rgb <0.9, 0.9, 0.9> } finish { ambient 0.3 diffuse 0.7 } }
#declare T_glass = texture { pigment { rgbt <1, 1, 1, 0.9> }
  finish { ambient 0 diffuse 0 phong 1.570796 phong_size 2000 reflection { rgb <0.1, 0.1, 0.1> } } }

plane { <0, 1, 0>, 0 texture { T_floor } }

// Tiles 1 x 1 in the plane z = -2, x from -4 to 4, y from 0 to 4, blue where the column and row
// add up to an even number; each rectangle (p0, a = x, b = y) as whitted's two triangles
// (p0, p0+a, p0+a+b), (p0, p0+a+b, p0+b).
mesh {
  #declare I = 0;
  #while (I < 8)
    #declare J = 0;
    #while (J < 4)
      #declare P0 = <-4 + I, J, -2>;
      #declare T = texture { #if (mod(I + J, 2) = 0) T_blue #else T_white #end }
      triangle { P0, P0 + <1, 0, 0>, P0 + <1, 1, 0> texture { T } }
      triangle { P0, P0 + <1, 1, 0>, P0 + <0, 1, 0> texture { T } }
      #declare J = J + 1;
    #end
    #declare I = I + 1;
  #end
}

#declare Glass_shape = box { <-1.5, 0, -0.25>, <1.5, 2, 0.25> rotate 30*y translate <0, 0.01, 0.5> }
object { Glass_shape texture { T_glass } interior { ior 1.5 } #if (OpaqueShadows) no_shadow #end }
#if (OpaqueShadows)
  object { Glass_shape pigment { rgb 0 } no_image no_reflection }  // the glass's opaque shadow
#end
