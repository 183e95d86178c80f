// The first screen: one big button. Arriving here ends whatever session the screen had.
import {$} from '../dom.js';

export function welcomeScreen(station) {
  $('#welcome-start').addEventListener('click', () => station.show('consent'));
  return {
    enter() { station.endSession(); },
  };
}
