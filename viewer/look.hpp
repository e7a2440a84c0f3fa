#pragma once

namespace d2m::viewer {

// Studio is the working view: a grid floor that shows where the dancer travels, one soft light.
// Stage is for a show: the floor is a pool of light around the dancer fading into a dark background,
// a warm key light and a cool rim light that keeps the figure apart from the dark, and contact shadows
// under whatever touches the floor.
enum class Look { Studio, Stage };

}  // namespace d2m::viewer
