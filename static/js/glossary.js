// The glossary (STA, LTA, inhibition A, the period-2 bound, MAXNET, tick, the engines): a
// dialog in the page (no network), opened at an entry by every term link in the UI
// (<a class="term" data-term="...">) and by the Glossary button.

const $ = (id) => document.getElementById(id);

export function openGlossary(term = null) {
  const dialog = $("glossary");
  const help = $("help");
  if (help?.open) help.close(); // one modal at a time
  for (const dt of dialog.querySelectorAll("dt.current")) dt.classList.remove("current");
  if (!dialog.open) dialog.showModal();
  const entry = term ? $(`gloss-${term}`) : null;
  if (entry) {
    entry.classList.add("current");
    entry.scrollIntoView({ block: "start" });
  }
  dialog.dataset.term = entry ? term : "";
}

export function installGlossary() {
  document.addEventListener("click", (e) => {
    const link = e.target.closest?.("a.term[data-term]");
    if (!link) return;
    e.preventDefault(); // no jump of the page to the anchor
    openGlossary(link.dataset.term);
  });
  $("btn-glossary").addEventListener("click", () => openGlossary());
}
