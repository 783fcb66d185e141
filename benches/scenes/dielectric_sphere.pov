// The dielectric sphere and water drop over a floor of red and yellow tiles
// (scenes/dielectric_sphere.toml in POV-Ray 3.7 terms, written by hand after four_orbs_lit.pov's
// rules: light colour = ls/pi, phong = ks*pi, ambient = ka with ambient_light = the ambient ls,
// max_trace_level = depth + 1). Floor, light and camera are transparent_sphere.pov's.
//
// The book's Dielectric (Suffern ch. 28) in POV-Ray:
//   ka, kd (0, 0)     -> finish { ambient 0 diffuse 0 }
//   ks, exp (0.2, 2000) -> phong 0.2*pi phong_size 2000 (POV's phong is not scaled by the pigment's
//                        transparency, so it stays as large as whitted's)
//   eta_in / eta_out  -> interior { ior 1.5 } (glass, 1.5 / 1) and { ior 1.33 } (water, 1.33 / 1):
//                        only the ratio enters Snell's law and Fresnel's equations; POV tracks
//                        entering and leaving as whitted does
//   Fresnel reflection -> finish { reflection { 0, 1 fresnel on } }: POV's reflectivity is then
//                        the unpolarised Fresnel reflectance F for the relative index in the ray's
//                        direction (trace.cpp ComputeReflectivity, the same function of the angle
//                        as the book's FresnelReflector::fresnel), 1 past the critical angle
//   Fresnel transmission -> pigment { rgbt <1, 1, 1, 1> } (transmit 1: POV traces a refracted ray at
//                        every hit) with conserve_energy, which scales the transmitted part by
//                        1 - F (trace.cpp: filCol *= 1 - reflec); rgbf 1 would do the same, the
//                        filter colour being white
//   total internal reflection: F = 1 leaves no transmitted weight, so POV traces no refracted ray
//                        and one mirrored ray at full weight, whitted's "the whole reflected ray"
//                        (in a lone sphere a ray meets the surface from inside at the angle it
//                        went in, so it does not happen here: each hit spawns two rays in both)
//   cf_in             -> interior { fade_distance 1 fade_power 1001 fade_colour 1 + ln(cf_in) }
//                        (Dielectric_interior below). With fade_power >= 1000 POV 3.7 attenuates, per channel,
//                        by exp(-(1 - fade_colour) * d / fade_distance) for a distance d travelled
//                        inside (trace.cpp ComputeLightedTexture and ComputeShadowTexture); with
//                        fade_distance 1 and fade_colour = 1 + ln(cf_in) that is
//                        exp(ln(cf_in) * d) = cf_in^d, whitted's filter, exactly (fade_colour stays
//                        in [0, 1] for cf_in >= 1/e: 0.55 is the smallest here). cf_out is white in
//                        both materials (no filter outside), so it maps to nothing.
// What differs, and why the work per pixel stays the same:
//   - where the filter applies. whitted scales everything a ray that travelled d inside returns
//     (the hit's highlight, its reflected and its transmitted child) by cf_in^d. POV's fade scales
//     only what the hit at the end of that inside segment refracts out, not its Fresnel
//     reflection back inside (nor, with F = 1, its total internal reflection, which POV then
//     traces as the reflection, not as a refraction) nor its own highlight. Light that goes straight through (in, out) is filtered alike; light that
//     reflects inside before it leaves is filtered by its last inside segment alone in POV, so
//     POV's spheres are a little lighter (at 256x192 8% of pixels by more than 1/255, at most
//     15/255, every one of them lighter in POV). POV's absorbing media filter every segment
//     exactly, at the cost of a media pass over each: Declare=Media=1 makes the spheres hollow
//     and gives them media { absorption -ln(cf_in) } (method 1, one sample: exact for a constant
//     density) in place of the fade, and then the pictures agree (99.98% of pixels within 1/255);
//     it is a check of this difference, not the timed scene (it costs POV some 15% more).
//   - whitted scales the transmitted radiance by (1-F)/eta^2 at each crossing (1/eta^2 going in,
//     eta^2 coming out), POV by 1-F. Through the closed spheres the eta^2 cancel on every path
//     that enters and leaves; only the highlights seen on the inner surface and the few paths cut
//     inside by the depth limit differ. Weights change, rays do not: each dielectric hit spawns
//     one reflected and one refracted ray (one ray at total internal reflection) in both, to the
//     same depth (max_depth 6 = max_trace_level 7), with adc_bailout 0 so POV prunes no ray
//     whitted traces. The fade is a few multiplications per inside hit, no ray.
//   - whitted's dielectrics cast opaque shadows (the book's shadow rays ignore materials); POV's
//     let light through, filtered. With OpaqueShadows = 1 (the default) the spheres are no_shadow
//     and invisible twins (no_image no_reflection: shadow rays alone see them) cast the shadows,
//     so the shadow is whitted's and each shadow ray stops at its first hit, as whitted's does.
//     Declare=OpaqueShadows=0 gives POV's own filtered shadows (its shadow rays then go on through
//     the spheres, two more hits each).
//   - POV's phong lacks the book's (n.wi) factor; POV clamps each channel at 1 where whitted's
//     max_to_one scales the pixel (the highlights).
//   - the tiles are the same 72 triangles whitted makes of the 36 rectangles, as one mesh.
#version 3.7;
#ifndef (MaxTrace) #declare MaxTrace = 7; #end     // = Whitted max_depth + 1
#ifndef (Adc) #declare Adc = 0; #end               // 0 disables adaptive depth control; POV default is 1/255
#ifndef (OpaqueShadows) #declare OpaqueShadows = 1; #end  // 1: whitted's opaque dielectric shadows
#ifndef (Media) #declare Media = 0; #end           // 1: absorbing media in place of the fade (a check)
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
// Both dielectrics: ks 0.2, exp 2000, Fresnel reflection and transmission.
#declare T_dielectric = texture { pigment { rgbt <1, 1, 1, 1> }
  finish { ambient 0 diffuse 0 phong 0.628319 phong_size 2000 reflection { 0, 1 fresnel on } conserve_energy } }

// The interior of a dielectric of relative index Ior and inside filter Cf: cf^d over a distance d.
#macro Dielectric_interior(Ior, Cf)
  interior { ior Ior
    #if (Media)
      media { method 1 intervals 1 samples 1, 1 absorption -<ln(Cf.x), ln(Cf.y), ln(Cf.z)> }  // exp(ln(cf) d) = cf^d on every segment
    #else
      // exp(-(1 - fade_colour) d / fade_distance) = exp(ln(cf) d) = cf^d
      fade_distance 1 fade_power 1001 fade_colour rgb <1, 1, 1> + <ln(Cf.x), ln(Cf.y), ln(Cf.z)>
    #end
  }
#end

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

#declare Glass_shape = sphere { <-0.4, 1.3, 0>, 1.3 }  // eta_in 1.5, eta_out 1, cf_in <0.55, 0.8, 0.95>
#declare Water_shape = sphere { <1.9, 0.55, 1.2>, 0.55 } // eta_in 1.33, eta_out 1, cf_in <0.8, 0.95, 0.85>
object { Glass_shape texture { T_dielectric } Dielectric_interior(1.5, <0.55, 0.8, 0.95>)
  #if (OpaqueShadows) no_shadow #end #if (Media) hollow #end }
object { Water_shape texture { T_dielectric } Dielectric_interior(1.33, <0.8, 0.95, 0.85>)
  #if (OpaqueShadows) no_shadow #end #if (Media) hollow #end }
#if (OpaqueShadows)  // the dielectrics' opaque shadows
  object { Glass_shape pigment { rgb 0 } no_image no_reflection }
  object { Water_shape pigment { rgb 0 } no_image no_reflection }
#end
