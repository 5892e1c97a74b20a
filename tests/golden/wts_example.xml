<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
<!-- paper_fig1 exported by mitlkit; time scale 2: every constant is the model's rational constant times 2 (LCM of denominators), so 1 model time unit = 2 tool time units -->
	<declaration>// paper_fig1: exported by mitlkit
// time scale 2: every constant is the model's rational constant times 2 (LCM of denominators), so 1 model time unit = 2 tool time units
const int SCALE = 2;
bool green = false; // proposition green</declaration>
	<template>
		<name x="0" y="-40">paper_fig1</name>
		<declaration>// WTS paper_fig1: a position per state location, a move per transition location
clock paper_fig1_t;</declaration>
		<location id="id0" x="0" y="0">
			<name x="-20" y="-34">start</name>
			<label kind="comments" x="-20" y="34">time 0, before the first position</label>
			<committed/>
		</location>
		<location id="id1" x="0" y="200">
			<name x="-20" y="166">s0</name>
			<label kind="comments" x="-20" y="234">state s0 {green} [position]</label>
			<committed/>
		</location>
		<location id="id2" x="0" y="400">
			<name x="-20" y="366">s1</name>
			<label kind="comments" x="-20" y="434">state s1 [position]</label>
			<committed/>
		</location>
		<location id="id3" x="0" y="600">
			<name x="-20" y="566">s2</name>
			<label kind="comments" x="-20" y="634">state s2 [position]</label>
			<committed/>
		</location>
		<location id="id4" x="250" y="200">
			<name x="230" y="166">s0_to_s1</name>
			<label kind="invariant" x="230" y="217">paper_fig1_t &lt;= 2</label>
			<label kind="comments" x="230" y="234">s0 -&gt; s1, weight 1</label>
		</location>
		<location id="id5" x="250" y="400">
			<name x="230" y="366">s1_to_s2</name>
			<label kind="invariant" x="230" y="417">paper_fig1_t &lt;= 3</label>
			<label kind="comments" x="230" y="434">s1 -&gt; s2, weight 3/2</label>
		</location>
		<location id="id6" x="500" y="400">
			<name x="480" y="366">s1_to_s0</name>
			<label kind="invariant" x="480" y="417">paper_fig1_t &lt;= 4</label>
			<label kind="comments" x="480" y="434">s1 -&gt; s0, weight 2</label>
		</location>
		<location id="id7" x="250" y="600">
			<name x="230" y="566">s2_to_s1</name>
			<label kind="invariant" x="230" y="617">paper_fig1_t &lt;= 1</label>
			<label kind="comments" x="230" y="634">s2 -&gt; s1, weight 1/2</label>
		</location>
		<init ref="id0"/>
		<transition id="id8">
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="assignment" x="0" y="70">green = true</label>
		</transition>
		<transition id="id9">
			<source ref="id1"/>
			<target ref="id4"/>
			<label kind="assignment" x="125" y="170">paper_fig1_t = 0</label>
		</transition>
		<transition id="id10">
			<source ref="id4"/>
			<target ref="id2"/>
			<label kind="guard" x="125" y="270">paper_fig1_t == 2</label>
			<label kind="assignment" x="125" y="287">green = false</label>
		</transition>
		<transition id="id11">
			<source ref="id2"/>
			<target ref="id5"/>
			<label kind="assignment" x="125" y="370">paper_fig1_t = 0</label>
		</transition>
		<transition id="id12">
			<source ref="id5"/>
			<target ref="id3"/>
			<label kind="guard" x="125" y="470">paper_fig1_t == 3</label>
			<label kind="assignment" x="125" y="487">green = false</label>
		</transition>
		<transition id="id13">
			<source ref="id2"/>
			<target ref="id6"/>
			<label kind="assignment" x="250" y="370">paper_fig1_t = 0</label>
		</transition>
		<transition id="id14">
			<source ref="id6"/>
			<target ref="id1"/>
			<label kind="guard" x="250" y="270">paper_fig1_t == 4</label>
			<label kind="assignment" x="250" y="287">green = true</label>
		</transition>
		<transition id="id15">
			<source ref="id3"/>
			<target ref="id7"/>
			<label kind="assignment" x="125" y="570">paper_fig1_t = 0</label>
		</transition>
		<transition id="id16">
			<source ref="id7"/>
			<target ref="id2"/>
			<label kind="guard" x="125" y="470">paper_fig1_t == 1</label>
			<label kind="assignment" x="125" y="487">green = false</label>
		</transition>
	</template>
	<system>system paper_fig1;</system>
	<queries>
		<query>
			<formula>A[] not deadlock</formula>
			<comment>Sanity check. Yes (expected): no run dead-ends, as every state of a WTS has an outgoing transition; the timestamps are the sums of the (scaled) weights. No: the export is broken.</comment>
		</query>
	</queries>
</nta>
