// What is captured, stored, for how long, who sees it, how to delete it. Nothing is captured
// without the explicit yes: the scan screen sends the consent only after it.
import {$} from '../dom.js';

export function consentScreen(station) {
  $('#consent-no').addEventListener('click', () => station.show('welcome'));
  $('#consent-yes').addEventListener('click', () => station.show('scan', {consented: true}));
  return {idle: true, enter: () => station.refreshStatus()};
}
