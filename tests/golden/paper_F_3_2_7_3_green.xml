<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
<!-- F_3_2_7_3_green exported by mitlkit; time scale 6: every constant is the model's rational constant times 6 (LCM of denominators), so 1 model time unit = 6 tool time units -->
	<declaration>// F_3_2_7_3_green: exported by mitlkit
// time scale 6: every constant is the model's rational constant times 6 (LCM of denominators), so 1 model time unit = 6 tool time units
const int SCALE = 6;
// Composition with your own model: replace the letter process Env by it. Before each position it sets the proposition variables, then synchronises on read with F_3_2_7_3_green once (the first position at time 0, each later one strictly later). TChecker: hand over from committed locations labelled position whose only exits are read edges, keep the time-divergence gadget and the Büchi check above; UPPAAL: replace the Env conditions in the queries by your model's. A yes/CYCLE true then means some run of your model satisfies the formula; export the negation to check that every run satisfies it.
bool green = false; // proposition green
chan read;</declaration>
	<template>
		<name x="0" y="-40">Env</name>
		<declaration>// letter process: sets one letter per position, then hands it to the TBA on read
clock Env_t;</declaration>
		<location id="id0" x="0" y="0">
			<name x="-20" y="-34">set0</name>
			<label kind="comments" x="-20" y="34">choosing the letter</label>
			<committed/>
		</location>
		<location id="id1" x="250" y="0">
			<name x="230" y="-34">set1</name>
			<label kind="comments" x="230" y="34">letter set: read now [position]</label>
			<committed/>
		</location>
		<location id="id2" x="250" y="200">
			<name x="230" y="166">wait</name>
			<label kind="comments" x="230" y="234">time passes between positions</label>
		</location>
		<init ref="id0"/>
		<transition id="id3">
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="assignment" x="125" y="-30">green = false</label>
		</transition>
		<transition id="id4">
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="assignment" x="125" y="-30">green = true</label>
		</transition>
		<transition id="id5">
			<source ref="id1"/>
			<target ref="id2"/>
			<label kind="synchronisation" x="250" y="70">read!</label>
			<label kind="assignment" x="250" y="87">Env_t = 0</label>
		</transition>
		<transition id="id6">
			<source ref="id2"/>
			<target ref="id0"/>
			<label kind="guard" x="125" y="70">Env_t &gt; 0</label>
			<label kind="comments" x="125" y="87">positions strictly later in time</label>
		</transition>
	</template>
	<template>
		<name x="0" y="-40">F_3_2_7_3_green</name>
		<declaration>// TBA F[3/2,7/3] green: one edge per position, read on read
clock F_3_2_7_3_green_c;</declaration>
		<location id="id7" x="0" y="0">
			<name x="-20" y="-34">q0</name>
		</location>
		<location id="id8" x="250" y="0">
			<name x="230" y="-34">q1</name>
			<label kind="comments" x="230" y="34">[accepting]</label>
		</location>
		<location id="id9" x="0" y="200">
			<name x="-20" y="166">q2</name>
		</location>
		<init ref="id7"/>
		<transition id="id10">
			<source ref="id7"/>
			<target ref="id7"/>
			<label kind="guard" x="0" y="-95">F_3_2_7_3_green_c &lt;= 14</label>
			<label kind="synchronisation" x="0" y="-78">read?</label>
			<nail x="-40" y="-70"/>
			<nail x="40" y="-70"/>
		</transition>
		<transition id="id11">
			<source ref="id7"/>
			<target ref="id9"/>
			<label kind="guard" x="0" y="70">F_3_2_7_3_green_c &lt; 9</label>
			<label kind="synchronisation" x="0" y="87">read?</label>
			<label kind="assignment" x="0" y="104">F_3_2_7_3_green_c = 0</label>
		</transition>
		<transition id="id12">
			<source ref="id7"/>
			<target ref="id9"/>
			<label kind="guard" x="0" y="70">F_3_2_7_3_green_c &gt; 14</label>
			<label kind="synchronisation" x="0" y="87">read?</label>
			<label kind="assignment" x="0" y="104">F_3_2_7_3_green_c = 0</label>
		</transition>
		<transition id="id13">
			<source ref="id7"/>
			<target ref="id8"/>
			<label kind="guard" x="125" y="-30">green &amp;&amp; F_3_2_7_3_green_c &lt;= 14 &amp;&amp; F_3_2_7_3_green_c &gt;= 9</label>
			<label kind="synchronisation" x="125" y="-13">read?</label>
			<label kind="assignment" x="125" y="4">F_3_2_7_3_green_c = 0</label>
		</transition>
		<transition id="id14">
			<source ref="id8"/>
			<target ref="id8"/>
			<label kind="synchronisation" x="250" y="-95">read?</label>
			<label kind="assignment" x="250" y="-78">F_3_2_7_3_green_c = 0</label>
			<nail x="210" y="-70"/>
			<nail x="290" y="-70"/>
		</transition>
		<transition id="id15">
			<source ref="id9"/>
			<target ref="id9"/>
			<label kind="synchronisation" x="0" y="105">read?</label>
			<label kind="assignment" x="0" y="122">F_3_2_7_3_green_c = 0</label>
			<nail x="-40" y="130"/>
			<nail x="40" y="130"/>
		</transition>
	</template>
	<system>system Env, F_3_2_7_3_green;</system>
	<queries>
		<query>
			<formula>E&lt;&gt; (F_3_2_7_3_green.q1) &amp;&amp; Env.wait &amp;&amp; Env_t &gt; 0</formula>
			<comment>Exact Büchi non-emptiness. Every accepting location is absorbing (a self-loop reading any letter with no clock guard, resetting every clock of its invariant). Yes: an accepting location is reached and some positive time has passed there (Env waits after the read): reading one position per half of the smallest invariant bound (per time unit without one) from there on is an accepted timed word. No: no run reaches one, so no timed word is accepted.</comment>
		</query>
	</queries>
</nta>
