// The library's 2-D maps as options of a map picker (value "map:NAME"), for the pages that
// draw one grid (compare, fleet); a library that cannot be listed is said through `say`.

import { request } from "../api.js";

export async function addLibraryMaps(select, say) {
  try {
    const maps = await request("GET", "/api/maps");
    for (const m of maps) {
      if (m.shape.length !== 2) continue; // these pages draw 2-D grids
      const option = document.createElement("option");
      option.value = `map:${m.name}`;
      option.textContent = `${m.name} (${m.height} × ${m.width})`;
      select.append(option);
    }
  } catch (err) {
    say(`the library is not available: ${err.message}`, "error");
  }
}
